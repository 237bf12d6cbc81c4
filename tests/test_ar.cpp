// AR: poses on OpenCV's sample photos against calibrateCamera's extrinsics, the corner-order
// rule, the board -> scene frame, intrinsics files, One-Euro smoothing, the synthetic video
// round trip, ArUco, and bad input through the built CLI.
#include <sys/wait.h>
#include <csignal>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "ar/photo.h"
#include "fss/ar/ar.h"
#include "fss/ar/synthetic.h"
#include "fss/error.h"
#include "fss/image.h"
#include "fss/renderer.h"
#include "fss/scene.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace {

using fss::test::data_dir;
fs::path photos() { return data_dir() / "photos"; }

std::string fmt_name(int i) {
  char b[32];
  std::snprintf(b, sizeof b, "left%02d.jpg", i);
  return b;
}

// left01..left14 without left10: the 13 views of left_intrinsics.yml, in order.
std::vector<std::string> sample_names() {
  std::vector<std::string> v;
  for (int i = 1; i <= 14; ++i)
    if (i != 10) v.push_back(fmt_name(i));
  return v;
}

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() /
            ("fss_test_ar_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  // Files other than the ones the test made itself.
  std::size_t count() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path_), fs::directory_iterator()));
  }

 private:
  fs::path path_;
};

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

double rotation_difference_deg(const glm::dvec3& a, const glm::dvec3& b) {
  cv::Mat Ra, Rb;
  cv::Rodrigues(cv::Vec3d(a.x, a.y, a.z), Ra);
  cv::Rodrigues(cv::Vec3d(b.x, b.y, b.z), Rb);
  cv::Mat d = Ra.t() * Rb;
  cv::Vec3d r;
  cv::Rodrigues(d, r);
  return cv::norm(r) * 180.0 / M_PI;
}

struct CliRun {
  int code = -1;
  std::string err;
};
CliRun run_cli(const std::string& args) {
  const std::string errfile = (fs::temp_directory_path() /
                               ("fss_test_ar_err_" + std::to_string(::getpid()))).string();
  const std::string cmd = std::string(FSS_CLI) + " " + args + " 2>" + errfile + " >/dev/null";
  int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(errfile);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  fs::remove(errfile);
  return r;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

const char* kLight = R"(
[[light]]
type = "rect"
center = [-0.05, 0.35, -0.05]
normal = [0.4, -1.0, 0.4]
size = [0.1, 0.1]
samples = 4
)";

}  // namespace

TEST(ArFrames, SceneFromBoardIsAProperRotation) {
  const glm::dmat3 m = fss::scene_from_board();
  EXPECT_NEAR(glm::determinant(m), 1.0, 1e-12);
  EXPECT_NEAR(glm::length(m * glm::dvec3(0, 0, -1) - glm::dvec3(0, 1, 0)), 0.0, 1e-12);  // up
  EXPECT_NEAR(glm::length(m * glm::dvec3(1, 0, 0) - glm::dvec3(1, 0, 0)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(m * glm::dvec3(0, 1, 0) - glm::dvec3(0, 0, 1)), 0.0, 1e-12);
}

TEST(ArFrames, CameraMatricesProjectBoardCornersWhereOpenCVDoes) {
  // A board point seen through the composed AR camera lands where projectPoints puts it.
  fss::Intrinsics k = fss::default_intrinsics(640, 480);
  const glm::dvec3 rvec(0.3, -0.2, 0.1), tvec(-0.1, 0.05, 0.5);
  fss::Camera cam = fss::ar_camera(fss::Camera{}, k, rvec, tvec);
  glm::mat4 view, proj;
  fss::camera_matrices(cam, 640, 480, view, proj);
  std::vector<cv::Point3f> pts = {{0, 0, 0}, {0.2f, 0.0f, 0.0f}, {0.1f, 0.125f, 0.0f}, {0.0f, 0.0f, -0.05f}};
  cv::Mat K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  std::vector<cv::Point2f> uv;
  cv::projectPoints(pts, cv::Vec3d(rvec.x, rvec.y, rvec.z), cv::Vec3d(tvec.x, tvec.y, tvec.z), K,
                    cv::noArray(), uv);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const glm::dvec3 s = fss::scene_from_board() * glm::dvec3(pts[i].x, pts[i].y, pts[i].z);
    glm::vec4 c = proj * view * glm::vec4(glm::vec3(s), 1.0f);
    const double u = (c.x / c.w * 0.5 + 0.5) * 640 - 0.5;
    const double v = (0.5 - c.y / c.w * 0.5) * 480 - 0.5;
    EXPECT_NEAR(u, uv[i].x, 1e-3) << i;
    EXPECT_NEAR(v, uv[i].y, 1e-3) << i;
  }
  // The board's out-of-plane point (z < 0, towards the camera) is scene y > 0.
  EXPECT_GT((fss::scene_from_board() * glm::dvec3(0, 0, -0.05)).y, 0.0);
}

TEST(ArFrames, ArScenesAreMultisampledUnlessTheFileSaysOtherwise) {
  const fss::Intrinsics k = fss::default_intrinsics(640, 480);
  const fss::Scene plain = fss::parse_scene(std::string("[ar]\n") + kLight, "plain.toml", ".");
  EXPECT_EQ(fss::ar_scene(plain, k, 640, 480).render.msaa, fss::kArMsaa);
  const fss::Scene one = fss::parse_scene(std::string("[ar]\n[render]\nmsaa = 1\n") + kLight, "one.toml", ".");
  EXPECT_EQ(fss::ar_scene(one, k, 640, 480).render.msaa, 1);
  // A scene without [ar] keeps one sample.
  EXPECT_EQ(fss::parse_scene(kLight, "still.toml", ".").render.msaa, 1);
}

TEST(ArFrames, CornerOrderFallbackTakesTheTopLeftCornerFirst) {
  std::vector<glm::dvec2> c;
  for (int r = 0; r < 2; ++r)
    for (int i = 0; i < 3; ++i) c.push_back({100.0 + 10 * i, 50.0 + 10 * r});
  auto rev = std::vector<glm::dvec2>(c.rbegin(), c.rend());
  fss::canonical_corner_order(rev, 3, 2);
  EXPECT_EQ(rev.front(), c.front());
  EXPECT_EQ(rev.back(), c.back());
}

TEST(ArPose, SamplePhotosMatchCalibrateCameraExtrinsics) {
  const fs::path yml = photos() / "left_intrinsics.yml";
  if (!fs::exists(yml) || !fs::exists(photos() / "left01.jpg"))
    GTEST_SKIP() << "sample photos missing (run scripts/setup.sh)";
  const fss::Intrinsics k = fss::load_intrinsics(yml);
  cv::FileStorage fsr(yml.string(), cv::FileStorage::READ);
  cv::Mat ext;
  fsr["extrinsic_parameters"] >> ext;
  ASSERT_EQ(ext.rows, 13);
  fss::ArTarget target;  // 9 x 6, 25 mm: the defaults
  fss::Tracker tracker(target, k);
  const auto names = sample_names();
  int matched = 0;
  for (int i = 0; i < 13; ++i) {
    cv::Mat img = cv::imread((photos() / names[i]).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << names[i];
    fss::PoseMeasurement m = tracker.track(img.ptr<std::uint8_t>(), img.cols, img.rows, 3);
    ASSERT_TRUE(m.found) << names[i];
    const glm::dvec3 rv(ext.at<double>(i, 0), ext.at<double>(i, 1), ext.at<double>(i, 2));
    const glm::dvec3 tv(ext.at<double>(i, 3), ext.at<double>(i, 4), ext.at<double>(i, 5));
    const double dr = rotation_difference_deg(m.rvec, rv);
    const double dt = glm::length(m.tvec - tv) * 1000.0;
    std::printf("%s  %-24s rms %.3f px  rotation %.3f deg  translation %.3f mm\n", names[i].c_str(),
                m.detector.c_str(), m.rms_px, dr, dt);
    EXPECT_LT(m.rms_px, 1.5) << names[i];
    if (dr < 0.5 && dt < 2.0) ++matched;
  }
  EXPECT_GE(matched, 3);
  EXPECT_EQ(matched, 13) << "the corner-order rule should give calibrateCamera's origin on every view";
}

TEST(ArIntrinsics, DefaultAndScaling) {
  fss::Intrinsics d = fss::default_intrinsics(640, 480);
  EXPECT_DOUBLE_EQ(d.fx, 640);
  EXPECT_DOUBLE_EQ(d.cx, 319.5);
  EXPECT_DOUBLE_EQ(d.cy, 239.5);
  fss::Intrinsics h = fss::fit_intrinsics(d, 320, 240);
  EXPECT_DOUBLE_EQ(h.fx, 320);
  EXPECT_DOUBLE_EQ(h.cx, 159.5);
  EXPECT_THROW(fss::fit_intrinsics(d, 640, 640), fss::InputError);
}

// What fuzz/fuzz_calibration.cpp found (docs/reliability.md), kept as regressions: an XML
// file on which cv::FileStorage dereferences null (now read in a child process), a YAML file
// whose root is not a map (an OpenCV assertion), a matrix of 200000 x 200000 (48 GB asked
// for), and control bytes. Each is one InputError naming the file.
TEST(ArIntrinsics, FuzzFindsAreInputErrors) {
  TempDir dir;
  const fs::path data = fs::path(FSS_SOURCE_DIR) / "tests" / "data" / "calibration";
  const fs::path nul = dir.path() / "nul.yml";
  std::string with_nul = "%YAML:1.0\n---\nimage_width: 6";
  with_nul.push_back('\0');
  write(nul, with_nul + "40\n");
  const std::pair<fs::path, const char*> cases[] = {
      {data / "fuzz-xml-null-deref.xml", "expected an OpenCV calibration file"},
      {data / "fuzz-root-not-a-map.yml", "not a usable OpenCV calibration file"},
      {data / "huge-matrix.xml", "camera_matrix: 200000 x 200000 values"},
      {nul, "control character 0x00"},
  };
  for (const auto& [file, expect] : cases) {
    try {
      fss::load_intrinsics(file);
      ADD_FAILURE() << file << " was accepted";
    } catch (const fss::InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(file.string() + ": ", 0), 0u) << m;
      EXPECT_NE(m.find(expect), std::string::npos) << m;
    }
  }
}

TEST(ArIntrinsics, GarbageFilesAreInputErrors) {
  TempDir dir;
  const fs::path junk = dir.path() / "junk.yml";
  write(junk, "%YAML:1.0\n---\n: [ this is : not { yaml\n");
  EXPECT_THROW(fss::load_intrinsics(junk), fss::InputError);
  const fs::path nok = dir.path() / "nok.yml";
  write(nok, "%YAML:1.0\n---\nimage_width: 640\n");
  try {
    fss::load_intrinsics(nok);
    FAIL();
  } catch (const fss::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera_matrix"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fss::load_intrinsics(dir.path() / "missing.yml"), fss::InputError);
  // Numbers that parse but make no camera: an infinite focal length (it passed "> 0" and
  // rendered nothing), a non-finite principal point, a non-integral or huge image size.
  auto matrix = [](const std::string& fx, const std::string& cx) {
    return "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [" + fx +
           ", 0, " + cx + ", 0, 500, 240, 0, 0, 1]\n";
  };
  const struct {
    const char* name;
    std::string text, expect;
  } bad[] = {
      {"inf.yml", matrix(".Inf", "320"), "expected finite positive focal lengths"},
      {"nancx.yml", matrix("500", ".NaN"), "expected a finite principal point"},
      {"width.yml", matrix("500", "320") + "image_width: 1e9\n", "image_width: expected a whole number of pixels"},
  };
  for (const auto& b : bad) {
    const fs::path f = dir.path() / b.name;
    write(f, b.text);
    try {
      fss::load_intrinsics(f);
      ADD_FAILURE() << b.name << " accepted";
    } catch (const fss::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(b.expect), std::string::npos) << b.name << ": " << e.what();
    }
  }
}

TEST(ArSmoothing, StillInputStaysStillAndNoiseIsReduced) {
  fss::PoseSmoothing o;
  fss::PoseFilter f(o);
  cv::RNG rng(7);
  double raw = 0, smooth = 0;
  glm::dvec3 prev(0.0);
  for (int i = 0; i < 120; ++i) {
    glm::dvec3 r(0.3, -0.2, 0.1), t(0.05 + rng.gaussian(0.001), 0.0, 0.4);
    const double tx = t.x;
    f.filter(i / 30.0, r, t);
    if (i > 30) {
      raw += (tx - 0.05) * (tx - 0.05);
      smooth += (t.x - 0.05) * (t.x - 0.05);
    }
    EXPECT_NEAR(glm::length(r - glm::dvec3(0.3, -0.2, 0.1)), 0.0, 1e-9);
    prev = t;
  }
  EXPECT_LT(smooth, 0.25 * raw);
}

TEST(ArVideo, SyntheticVideoRoundTrip) {
  TempDir dir;
  const fs::path clip = dir.path() / "board.mp4", calib = dir.path() / "board.yml";
  fss::SyntheticVideo o;
  o.frames = 24;
  o.still_frames = 6;
  o.hide_from = 14;
  o.hide_to = 17;
  const std::string codec = fss::write_synthetic_board_video(clip, calib, {}, o);
  std::printf("synthetic video codec: %s\n", codec.c_str());
  cv::VideoCapture cap(clip.string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  int n = 0;
  cv::Mat f;
  const fss::Intrinsics k = fss::load_intrinsics(calib);
  fss::Tracker tracker(fss::ArTarget{}, k);
  while (cap.read(f)) {
    auto m = tracker.track(f.ptr<std::uint8_t>(), f.cols, f.rows, 3);
    EXPECT_EQ(m.found, !(n >= 14 && n < 17)) << "frame " << n;
    if (m.found) EXPECT_LT(m.rms_px, 0.5) << n;
    ++n;
  }
  EXPECT_EQ(n, 24);
  // No temporary file is left beside it.
  EXPECT_EQ(dir.count(), 2u);
}

TEST(ArVideo, CliRendersEveryFrameAndHoldsTheLostOnes) {
  const fs::path bunny = data_dir() / "meshes" / "bunny00.off";
  TempDir dir;
  const fs::path clip = dir.path() / "board.mp4", calib = dir.path() / "board.yml";
  fss::SyntheticVideo o;
  o.frames = 20;
  o.hide_from = 8;
  o.hide_to = 14;
  fss::write_synthetic_board_video(clip, calib, {}, o);
  const fs::path scene = dir.path() / "scene.toml";
  write(scene, std::string("[ar]\nlost_frames = 3\n[render]\nshadow_map_size = 256\n"
                           "[[object]]\nshape = \"sphere\"\nradius = 0.02\nposition = [0.1, 0.02, 0.06]\n") +
                   kLight);
  const fs::path out = dir.path() / "out.mp4", pose = dir.path() / "pose.json";
  CliRun r = run_cli("-v ar " + q(scene) + " --video " + q(clip) + " --intrinsics " + q(calib) +
                  " -o " + q(out) + " --pose-out " + q(pose));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("target lost"), std::string::npos) << r.err;
  // Only the camera moves: the shadow maps are rendered once for the 17 drawn frames, or every
  // frame when asked (--redraw-shadows).
  EXPECT_NE(r.err.find("shadow-map passes: 1\n"), std::string::npos) << r.err;
  {
    const fs::path again = dir.path() / "again.mp4";
    CliRun rr = run_cli("-v ar " + q(scene) + " --video " + q(clip) + " --intrinsics " + q(calib) +
                        " -o " + q(again) + " --redraw-shadows");
    ASSERT_EQ(rr.code, 0) << rr.err;
    EXPECT_NE(rr.err.find("shadow-map passes: 17 (--redraw-shadows)"), std::string::npos) << rr.err;
  }
  cv::VideoCapture cap(out.string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  int n = 0;
  cv::Mat f;
  while (cap.read(f)) ++n;
  EXPECT_EQ(n, 20);
  std::ifstream in(pose);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string js = ss.str();
  auto count = [&](const std::string& s) {
    std::size_t c = 0;
    for (auto p = js.find(s); p != std::string::npos; p = js.find(s, p + 1)) ++c;
    return c;
  };
  EXPECT_EQ(count("\"state\": \"tracked\""), 14u);
  EXPECT_EQ(count("\"state\": \"held\""), 3u);
  EXPECT_EQ(count("\"state\": \"lost\""), 3u);
  (void)bunny;
}

// A printed board texture `tex` (texture pixel = A * board metres) seen by the default
// 640x480 camera from pose (rv, tv), on grey; then tracked, and the pose checked against the
// truth: rotation within 0.5 degrees, translation within 2 mm, RMS under 0.5 px.
void expect_tracked_pose(const fss::ArTarget& t, const cv::Mat& tex, const cv::Matx33d& A,
                         const cv::Vec3d& rv, const cv::Vec3d& tv, int points) {
  const fss::Intrinsics k = fss::default_intrinsics(640, 480);
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  cv::Matx33d R;
  cv::Rodrigues(rv, R);
  const cv::Matx33d P(R(0, 0), R(0, 1), tv[0], R(1, 0), R(1, 1), tv[1], R(2, 0), R(2, 1), tv[2]);
  cv::Mat img(480, 640, CV_8UC1, cv::Scalar(128));
  cv::warpPerspective(tex, img, cv::Mat(K * P * A.inv()), img.size(), cv::INTER_LINEAR,
                      cv::BORDER_TRANSPARENT);
  fss::Tracker tracker(t, k);
  auto m = tracker.track(img.ptr<std::uint8_t>(), img.cols, img.rows, 1);
  ASSERT_TRUE(m.found);
  EXPECT_EQ(m.points, points);
  EXPECT_LT(m.rms_px, 0.5);
  EXPECT_LT(rotation_difference_deg(m.rvec, {rv[0], rv[1], rv[2]}), 0.5);
  EXPECT_LT(glm::length(m.tvec - glm::dvec3(tv[0], tv[1], tv[2])), 0.002);
}

TEST(ArAruco, GridBoardPoseFromARenderedImage) {
  // Markers drawn where the board frame says they are, seen by a known camera.
  fss::ArTarget t;
  t.type = fss::ArTarget::Type::Aruco;
  t.cols = 4;
  t.rows = 3;
  t.marker = 0.04f;
  t.separation = 0.01f;
  const double ppm = 4000;  // texture pixels per metre
  const int margin = 40;
  const int W = static_cast<int>((4 * 0.05 - 0.01) * ppm) + 2 * margin;
  const int H = static_cast<int>((3 * 0.05 - 0.01) * ppm) + 2 * margin;
  cv::Mat tex(H, W, CV_8UC1, cv::Scalar(255));
  auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  for (int id = 0; id < 12; ++id) {
    cv::Mat m;
    cv::aruco::drawMarker(dict, id, static_cast<int>(0.04 * ppm), m, 1);
    m.copyTo(tex(cv::Rect(margin + static_cast<int>((id % 4) * 0.05 * ppm),
                          margin + static_cast<int>((id / 4) * 0.05 * ppm), m.cols, m.rows)));
  }
  const cv::Matx33d A(ppm, 0, margin - 0.5, 0, ppm, margin - 0.5, 0, 0, 1);
  expect_tracked_pose(t, tex, A, {0.25, -0.15, 0.05}, {-0.09, -0.07, 0.45}, 48);
}

// Bad input through the built command line: exit 2, a message naming the file, nothing written.
class ArCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(photos() / "left01.jpg")) GTEST_SKIP() << "sample photos missing";
    scene_ = dir_.path() / "scene.toml";
    write(scene_, std::string("[ar]\n[[object]]\nshape = \"sphere\"\nradius = 0.02\n"
                              "position = [0.1, 0.02, 0.06]\n") + kLight);
  }
  void expect_input_error(const std::string& args, const std::string& needle) {
    const std::size_t before = dir_.count();
    CliRun r = run_cli("ar " + q(scene_) + " -o " + q(dir_.path() / "out.png") + " --pose-out " +
                    q(dir_.path() / "pose.json") + " " + args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(dir_.count(), before) << "something was written";
  }
  TempDir dir_;
  fs::path scene_;
};

TEST_F(ArCli, MissingImage) { expect_input_error("--image " + q(dir_.path() / "nope.jpg"), "nope.jpg"); }

TEST_F(ArCli, CorruptImage) {
  write(dir_.path() / "bad.jpg", "\xff\xd8\xff garbage, not a JPEG");
  expect_input_error("--image " + q(dir_.path() / "bad.jpg"), "bad.jpg: cannot read image");
}

// A 1x1 photo made OpenCV's detector assert (exit 1); a photo too small to hold a board is bad
// input, named with its size.
TEST_F(ArCli, TinyPhoto) {
  const std::uint8_t pixel[3] = {128, 128, 128};
  fss::write_png(dir_.path() / "tiny.png", 1, 1, 3, pixel);
  expect_input_error("--image " + q(dir_.path() / "tiny.png"), "tiny.png: 1x1 pixels; expected at least 32x32");
}

TEST_F(ArCli, NoTargetInPhoto) {
  expect_input_error("--image " + q(photos() / "messi5.jpg"), "messi5.jpg: no 9x6 chessboard");
}

TEST_F(ArCli, WrongBoardSize) {
  write(scene_, std::string("[ar.target]\ncols = 7\nrows = 5\n") + kLight);
  expect_input_error("--image " + q(photos() / "left01.jpg"), "no 7x5 chessboard");
}

TEST_F(ArCli, GarbageCalibration) {
  write(dir_.path() / "calib.yml", "this is not a calibration\n{{{");
  expect_input_error("--image " + q(photos() / "left01.jpg") + " --intrinsics " +
                         q(dir_.path() / "calib.yml"),
                     "calib.yml");
}

TEST_F(ArCli, MissingAndCorruptVideo) {
  expect_input_error("--video " + q(dir_.path() / "nope.mp4") + "", "nope.mp4");
  write(dir_.path() / "bad.mp4", std::string(4096, 'x'));
  const std::size_t before = dir_.count();
  CliRun r = run_cli("ar " + q(scene_) + " -o " + q(dir_.path() / "out.mp4") + " --video " +
                  q(dir_.path() / "bad.mp4"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("bad.mp4: cannot decode video"), std::string::npos) << r.err;
  EXPECT_EQ(dir_.count(), before);
}

// The default AR output keeps the photo and draws the layer where the lens puts it: a small red
// sphere on the board's far corner, where lens distortion moves a point by pixels, lands where
// cv::projectPoints (with the distortion coefficients) puts its centre, and every pixel away
// from the receiver and the sphere is the photo's byte for byte.
TEST_F(ArCli, DistortedOverlayKeepsThePhotoAndLandsWhereTheLensPutsIt) {
  const double r = 0.006;
  const glm::dvec3 board_point(0.2, 0.125, 0.0);  // inner corner (8, 5)
  const glm::dvec3 up = fss::scene_from_board() * glm::dvec3(0.0, 0.0, -1.0);  // towards the camera
  const glm::dvec3 centre = fss::scene_from_board() * board_point + r * up;
  write(scene_, fmt::format("[ar]\n[[object]]\nshape = \"sphere\"\nradius = {}\n"
                            "position = [{}, {}, {}]\ncolor = [1.0, 0.0, 0.0]\n",
                            r, centre.x, centre.y, centre.z) + kLight);
  const fs::path out = dir_.path() / "out.png", pose = dir_.path() / "pose.json";
  const fs::path yml = photos() / "left_intrinsics.yml";
  CliRun run = run_cli("ar " + q(scene_) + " --image " + q(photos() / "left01.jpg") +
                       " --intrinsics " + q(yml) + " -o " + q(out) + " --pose-out " + q(pose));
  ASSERT_EQ(run.code, 0) << run.err;
  const cv::Mat img = cv::imread(out.string());
  const cv::Mat photo = fss::read_photo_bgr(photos() / "left01.jpg");
  ASSERT_EQ(img.size(), photo.size());

  const glm::dvec3 r3 = fss::test::json_vec3(pose, "rendered_rvec"), t3 = fss::test::json_vec3(pose, "rendered_tvec");
  ASSERT_FALSE(std::isnan(r3.x) || std::isnan(t3.x)) << "no rendered pose in " << pose;
  const cv::Vec3d rvec(r3.x, r3.y, r3.z), tvec(t3.x, t3.y, t3.z);
  cv::FileStorage fsr(yml.string(), cv::FileStorage::READ);
  cv::Mat K, D;
  fsr["camera_matrix"] >> K;
  fsr["distortion_coefficients"] >> D;
  // The sphere's centre in board coordinates (the frame the pose maps to the camera).
  const glm::dvec3 b = glm::transpose(fss::scene_from_board()) * centre;
  std::vector<cv::Point2d> lens, pinhole;
  cv::projectPoints(std::vector<cv::Point3d>{{b.x, b.y, b.z}}, rvec, tvec, K, D, lens);
  cv::projectPoints(std::vector<cv::Point3d>{{b.x, b.y, b.z}}, rvec, tvec, K, cv::Mat(), pinhole);
  // The test can tell: here the lens moves the point by more than 1.5 px.
  EXPECT_GT(cv::norm(lens[0] - pinhole[0]), 1.5);

  // The sphere's pixels: red where the photo is grey; their centroid, weighted by redness.
  double sw = 0.0, sx = 0.0, sy = 0.0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      const double red = p[2] - 0.5 * (p[0] + p[1]);
      if (red > 20.0) {
        sw += red;
        sx += red * x;
        sy += red * y;
      }
    }
  ASSERT_GT(sw, 0.0) << "no sphere drawn";
  const cv::Point2d centroid(sx / sw, sy / sw);
  EXPECT_LT(cv::norm(centroid - lens[0]), 1.0) << centroid << " vs " << lens[0];

  // Away from the receiver (the inner corners plus the 25 mm margin) and the sphere, by more
  // than 3 px: the photo's bytes.
  const double m = 0.025;
  std::vector<cv::Point3d> quad3 = {{-m, -m, 0}, {0.2 + m, -m, 0}, {0.2 + m, 0.125 + m, 0}, {-m, 0.125 + m, 0}};
  std::vector<cv::Point2d> quad2;
  cv::projectPoints(quad3, rvec, tvec, K, D, quad2);
  cv::Mat drawn = cv::Mat::zeros(img.size(), CV_8U);
  std::vector<cv::Point> poly;
  // The quad's edges are curved by the lens: sample them densely.
  for (int e = 0; e < 4; ++e)
    for (int k = 0; k < 50; ++k) {
      const cv::Point3d a = quad3[e], c = quad3[(e + 1) % 4];
      const double t = k / 50.0;
      std::vector<cv::Point2d> p;
      cv::projectPoints(std::vector<cv::Point3d>{a + t * (c - a)}, rvec, tvec, K, D, p);
      poly.emplace_back(cvRound(p[0].x), cvRound(p[0].y));
    }
  cv::fillPoly(drawn, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  cv::circle(drawn, cv::Point(cvRound(lens[0].x), cvRound(lens[0].y)), 20, cv::Scalar(255), cv::FILLED);
  cv::dilate(drawn, drawn, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
  int away = 0, same = 0, changed = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const bool equal = img.at<cv::Vec3b>(y, x) == photo.at<cv::Vec3b>(y, x);
      changed += !equal;
      if (drawn.at<std::uint8_t>(y, x)) continue;
      ++away;
      same += equal;
    }
  EXPECT_GT(away, img.rows * img.cols / 2);
  EXPECT_GE(same, 0.995 * away) << same << " of " << away;
  EXPECT_GT(changed, 100);  // the sphere and its shadow were drawn
}

TEST_F(ArCli, PhotoWritesPngAndPose) {
  const fs::path out = dir_.path() / "out.png", pose = dir_.path() / "pose.json";
  CliRun r = run_cli("ar " + q(scene_) + " --image " + q(photos() / "left01.jpg") + " --intrinsics " +
                  q(photos() / "left_intrinsics.yml") + " -o " + q(out) + " --pose-out " + q(pose));
  ASSERT_EQ(r.code, 0) << r.err;
  cv::Mat img = cv::imread(out.string());
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
  std::ifstream in(pose);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("\"reprojection_rms_px\""), std::string::npos);
}

TEST_F(ArCli, MissingEnvironment) {
  expect_input_error("--image " + q(photos() / "left01.jpg") + " --env " + q(dir_.path() / "nope.exr"),
                     "nope.exr");
}

// --env replaces the scene's lights by the panorama's: the shadow moves, so the composite
// changes, while the photo's pixels away from the object stay as they were.
TEST_F(ArCli, EnvironmentLightsTheScene) {
  const fs::path env = data_dir() / "hdri" / "city.exr";
  if (!fs::exists(env)) GTEST_SKIP() << "Blender's HDRIs missing (run scripts/setup.sh)";
  const fs::path plain = dir_.path() / "plain.png", lit = dir_.path() / "env.png";
  const std::string base = "ar " + q(scene_) + " --image " + q(photos() / "left01.jpg") +
                           " --intrinsics " + q(photos() / "left_intrinsics.yml");
  ASSERT_EQ(run_cli(base + " -o " + q(plain)).code, 0);
  CliRun r = run_cli(base + " -o " + q(lit) + " --env " + q(env));
  ASSERT_EQ(r.code, 0) << r.err;
  cv::Mat a = cv::imread(plain.string()), b = cv::imread(lit.string());
  ASSERT_EQ(a.size(), b.size());
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  cv::Mat grey;
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  const int changed = cv::countNonZero(grey);
  EXPECT_GT(changed, 100);
  EXPECT_LT(changed, a.total() / 4);  // only around the small sphere and its shadows
}

TEST(ArCharuco, BoardPoseFromARenderedImage) {
  // OpenCV's own drawing of a 5 x 4 ChArUco board, seen by a known camera; the board frame of
  // fss has its origin at the first inner chessboard corner (docs/ar.md).
  fss::ArTarget t;
  t.type = fss::ArTarget::Type::Charuco;
  t.cols = 5;
  t.rows = 4;
  t.square = 0.04f;
  t.marker = 0.03f;
  const double ppm = 4000;
  const int margin = 40;
  const int W = static_cast<int>(t.cols * t.square * ppm) + 2 * margin;
  const int H = static_cast<int>(t.rows * t.square * ppm) + 2 * margin;
  auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  auto board = cv::aruco::CharucoBoard::create(t.cols, t.rows, t.square, t.marker, dict);
  cv::Mat tex;
  board->draw(cv::Size(W, H), tex, margin, 1);
  // Board metres (origin at the first inner corner) -> texture pixel centres.
  const double o = margin + t.square * ppm - 0.5;
  const cv::Matx33d A(ppm, 0, o, 0, ppm, o, 0, 0, 1);
  expect_tracked_pose(t, tex, A, {-0.2, 0.25, 0.1}, {-0.08, -0.06, 0.5}, (t.cols - 1) * (t.rows - 1));
}

namespace {
// fss eval --video: jitter and flicker on the synthetic clip's still stretch.
TEST(TemporalEval, ReportsJitterAndFlickerOnTheStillStretch) {
  fss::test::TempDir dir("fss_temporal");
  const fs::path clip = dir.path() / "c.mp4", calib = dir.path() / "c.yml", truth = dir.path() / "t.json";
  fss::SyntheticVideo opt;
  opt.frames = 9;
  opt.still_frames = 6;
  opt.noise = 3.0;
  fss::write_synthetic_board_video(clip, calib, truth, opt);
  const fs::path scene = dir.path() / "s.toml";
  std::ofstream(scene) << "[ar]\n[ar.target]\ntype = \"chessboard\"\ncols = 9\nrows = 6\nsquare = 0.025\n"
                          "[render]\nshadow_map_size = 256\n[[object]]\nshape = \"sphere\"\nradius = 0.02\n"
                          "position = [0.1, 0.02, 0.0625]\n"
                       << kLight;
  const fs::path out = dir.path() / "out";
  CliRun run = run_cli("eval " + q(scene) + " --video " + q(clip) + " --truth " + q(truth) +
                       " --intrinsics " + q(calib) + " --techniques hard,sampled:4 -o " + q(out));
  ASSERT_EQ(run.code, 0) << run.err;
  std::ifstream in(out / "temporal.csv");
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "technique,flicker_true,flicker_raw,flicker_smoothed,pixels,jitter_raw_px,jitter_smoothed_px");
  std::vector<std::string> names;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), 7u) << line;
    names.push_back(f[0]);
    // Drawn with one true pose the picture does not change: no flicker at all.
    EXPECT_EQ(std::stod(f[1]), 0.0) << line;
    EXPECT_GE(std::stod(f[2]), 0.0);
    EXPECT_LT(std::stod(f[2]), 0.01);
    EXPECT_GT(std::stoul(f[4]), 10000u);  // receiver pixels compared per frame pair
    // The corner stays put to well under a pixel on a still camera (noise 3 levels).
    EXPECT_LT(std::stod(f[5]), 0.1);
    EXPECT_LT(std::stod(f[6]), 0.1);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"hard", "sampled:4"}));
  const std::string text = fss::test::slurp(out / "temporal.md");
  EXPECT_NE(text.find("still stretch frames 0..6 (7 frames)"), std::string::npos) << text;
  EXPECT_NE(text.find("Least flicker with the smoothed pose"), std::string::npos);
  // Not an AR scene, and a truth file for another clip: exit 2, one message.
  std::ofstream(dir.path() / "plain.toml") << "[[object]]\nshape = \"sphere\"\n" << kLight;
  run = run_cli("eval " + q(dir.path() / "plain.toml") + " --video " + q(clip) + " --truth " + q(truth) + " -o " + q(out));
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.err.find("--video needs an AR scene"), std::string::npos) << run.err;
  std::ofstream(dir.path() / "short.json") << "{\"frames\": [\n{\"frame\": 0, \"rvec\": [0, 0, 0], \"tvec\": [0, 0, 1]}\n]}\n";
  run = run_cli("eval " + q(scene) + " --video " + q(clip) + " --truth " + q(dir.path() / "short.json") + " -o " + q(out));
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.err.find("more frames than the 1 of"), std::string::npos) << run.err;
}
}  // namespace
