// `fss live` as a user runs it: a real GLFW window under Xvfb, the synthetic board video played
// frame by frame, scripted input delivered through the window's GLFW callbacks, and the
// screenshot of what the window showed checked against the true poses.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fss/ar/ar.h"
#include "fss/ar/synthetic.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

struct LiveRun {
  int code = -1;
  std::string out, err;
  std::map<std::string, std::string> summary;  // fss live's "key value" lines
};

// Under its own Xvfb server: a display number from the process id, so that two test
// processes running at once never race for one (xvfb-run -a can).
LiveRun run_live(const fs::path& dir, const std::string& args) {
  const fs::path out = dir / "live.out", err = dir / "live.err";
  const int display = 100 + ::getpid() % 800;
  const std::string cmd = fmt::format(
      "xvfb-run -n {} -s '-screen 0 1280x1024x24' {} live {} >{} 2>{}", display, FSS_CLI, args,
      q(out), q(err));
  const int status = std::system(cmd.c_str());
  LiveRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = fss::test::slurp(out);
  r.err = fss::test::slurp(err);
  std::istringstream lines(r.out);
  std::string k, v;
  while (lines >> k >> v) r.summary[k] = v;
  return r;
}

// The synthetic clip's first frames hold the camera still: its true pose there.
struct Clip {
  fs::path video, intrinsics;
  cv::Vec3d rvec, tvec;
  cv::Matx33d K;
};
Clip make_clip(const fs::path& dir) {
  Clip c;
  c.video = dir / "board.mp4";
  c.intrinsics = dir / "board.yml";
  const fs::path truth = dir / "truth.json";
  fss::SyntheticVideo opt;
  opt.frames = 12;
  opt.still_frames = 12;
  fss::write_synthetic_board_video(c.video, c.intrinsics, truth, opt);
  const glm::dvec3 r = fss::test::json_vec3(truth, "rvec"), t = fss::test::json_vec3(truth, "tvec");
  c.rvec = cv::Vec3d(r.x, r.y, r.z);
  c.tvec = cv::Vec3d(t.x, t.y, t.z);
  cv::FileStorage fsr(c.intrinsics.string(), cv::FileStorage::READ);
  cv::Mat K;
  fsr["camera_matrix"] >> K;
  c.K = cv::Matx33d(K);
  return c;
}

constexpr double kRadius = 0.008;
// A small red sphere resting on the board at board point `b` (metres, board frame).
std::string sphere_scene(const glm::dvec3& b) {
  const glm::dvec3 up = fss::scene_from_board() * glm::dvec3(0.0, 0.0, -1.0);
  const glm::dvec3 c = fss::scene_from_board() * b + kRadius * up;
  return fmt::format(R"([ar]
margin = 0.02
[ar.target]
type = "chessboard"
cols = 9
rows = 6
square = 0.025
[render]
technique = "sampled"
shadow_map_size = 256
[[object]]
shape = "sphere"
radius = {}
position = [{}, {}, {}]
color = [1.0, 0.0, 0.0]
[[light]]
type = "rect"
center = [-0.05, 0.35, -0.05]
normal = [0.4, -1.0, 0.4]
size = [0.1, 0.1]
parts = 4
)",
                     kRadius, c.x, c.y, c.z);
}

// Where the camera sees the centre of the sphere resting on board point `b`.
cv::Point2d projected_centre(const Clip& c, const glm::dvec3& b) {
  // The board frame's z points into the board: the centre is r "above" it, at z = -r.
  std::vector<cv::Point3d> p{{b.x, b.y, -kRadius}};
  std::vector<cv::Point2d> uv;
  cv::projectPoints(p, c.rvec, c.tvec, cv::Mat(c.K), cv::noArray(), uv);
  return uv[0];
}

// Centroid of the red pixels in the picture part (left W x H) of the screenshot.
cv::Point2d red_centroid(const fs::path& png, int W, int H, int* count) {
  const cv::Mat img = cv::imread(png.string());
  double sx = 0, sy = 0;
  int n = 0;
  for (int y = 0; y < std::min(H, img.rows); ++y)
    for (int x = 0; x < std::min(W, img.cols); ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);  // BGR
      if (p[2] > 80 && p[1] < 60 && p[0] < 60) {
        sx += x;
        sy += y;
        ++n;
      }
    }
  *count = n;
  return n ? cv::Point2d(sx / n, sy / n) : cv::Point2d(-1, -1);
}

class Live : public ::testing::Test {
 protected:
  fss::test::TempDir dir_{"fss_live"};
  fs::path scene_ = dir_.path() / "scene.toml";
  void write_scene(const std::string& text) { std::ofstream(scene_) << text; }
};

TEST_F(Live, ShowsTheObjectWhereThePoseSays) {
  const Clip clip = make_clip(dir_.path());
  const glm::dvec3 b(0.1, 0.0625, 0.0);  // the board's middle
  write_scene(sphere_scene(b));
  const fs::path shot = dir_.path() / "shot.png";
  LiveRun r = run_live(dir_.path(), q(scene_) + " --video " + q(clip.video) + " --intrinsics " +
                                              q(clip.intrinsics) + " --frames 6 --screenshot " + q(shot));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.summary["frames"], "6");
  EXPECT_EQ(r.summary["tracked"], "6");
  const cv::Mat img = cv::imread(shot.string());
  ASSERT_FALSE(img.empty());
  EXPECT_GE(img.cols, 640 + 300) << "the panel sits beside the 640 px picture";
  int n = 0;
  const cv::Point2d got = red_centroid(shot, 640, 480, &n);
  const cv::Point2d want = projected_centre(clip, b);
  std::printf("sphere centroid (%.2f, %.2f), projected centre (%.2f, %.2f), %d pixels\n", got.x,
              got.y, want.x, want.y, n);
  EXPECT_GT(n, 100);
  EXPECT_LT(cv::norm(got - want), 1.0);
}

TEST_F(Live, SwitchingTechniqueOrPartsKeepsTheMeshes) {
  const Clip clip = make_clip(dir_.path());
  write_scene(sphere_scene({0.1, 0.0625, 0.0}));
  const fs::path events = dir_.path() / "events.txt";
  // Keys 1-5 are the techniques in name order: fuzzy hard pcf pcss sampled.
  std::ofstream(events) << "# frame event\n2 key 2\n4 key 1\n6 key plus\n";
  LiveRun r = run_live(dir_.path(), q(scene_) + " --video " + q(clip.video) + " --intrinsics " +
                                              q(clip.intrinsics) + " --frames 8 --events " + q(events));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.summary["technique"], "fuzzy");
  // Built at the start, then hard, fuzzy, and fuzzy again for 9 parts; the meshes (the sphere
  // and the receiver) uploaded once.
  EXPECT_EQ(r.summary["technique_builds"], "4");
  EXPECT_EQ(r.summary["mesh_uploads"], "2");
  EXPECT_EQ(r.summary["shadow_passes"], "4");
}

TEST_F(Live, ClickingTheReceiverMovesTheObjectThere) {
  const Clip clip = make_clip(dir_.path());
  write_scene(sphere_scene({0.1, 0.0625, 0.0}));
  const glm::dvec3 target(0.05, 0.1, 0.0);  // inner corner (2, 4)
  std::vector<cv::Point3d> p{{target.x, target.y, 0.0}};
  std::vector<cv::Point2d> uv;
  cv::projectPoints(p, clip.rvec, clip.tvec, cv::Mat(clip.K), cv::noArray(), uv);
  const fs::path events = dir_.path() / "events.txt", shot = dir_.path() / "shot.png";
  std::ofstream(events) << fmt::format("3 click {:.4f} {:.4f}\n", uv[0].x, uv[0].y);
  LiveRun r = run_live(dir_.path(), q(scene_) + " --video " + q(clip.video) + " --intrinsics " +
                                              q(clip.intrinsics) + " --frames 6 --events " + q(events) +
                                              " --screenshot " + q(shot));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.summary["placements"], "1");
  int n = 0;
  const cv::Point2d got = red_centroid(shot, 640, 480, &n);
  const cv::Point2d want = projected_centre(clip, target);
  std::printf("moved sphere centroid (%.2f, %.2f), projected centre (%.2f, %.2f)\n", got.x, got.y,
              want.x, want.y);
  EXPECT_GT(n, 100);
  EXPECT_LT(cv::norm(got - want), 1.0);
}

TEST_F(Live, BadInputIsOneMessageAndExitTwo) {
  const Clip clip = make_clip(dir_.path());
  write_scene(sphere_scene({0.1, 0.0625, 0.0}));
  const fs::path events = dir_.path() / "events.txt";
  std::ofstream(events) << "1 key 2\n5 press 3 4\n";
  LiveRun r = run_live(dir_.path(), q(scene_) + " --video " + q(clip.video) + " --events " + q(events) + " --frames 2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(events.string() + ":2: \"press\": expected click or key"), std::string::npos) << r.err;
  r = run_live(dir_.path(), q(scene_) + " --video " + q(dir_.path() / "none.mp4") + " --frames 2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("none.mp4: file not found"), std::string::npos) << r.err;
  r = run_live(dir_.path(), q(scene_) + " --video " + q(clip.video) + " --screenshot " + q(dir_.path() / "s.jpg") + " --frames 2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--screenshot"), std::string::npos) << r.err;
}

}  // namespace
