// Receivers from depth: a synthetic slope and step give meshes on the analytic
// back-projection, discontinuities are cut, disparity converts to depth, the mesh lands in
// the world through the camera, and bad input names the file. The aloe pair when present.
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "test_util.h"
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "fss/depth_receiver.h"
#include "fss/prepare.h"
#include "fss/error.h"
#include "fss/scene.h"

namespace fs = std::filesystem;

namespace {

using TempDir = fss::test::TempDir;

const glm::vec4 kK{100.0f, 110.0f, 31.5f, 23.5f};  // fx, fy, cx, cy of a 64 x 48 image

fss::DepthImage make_depth(int w, int h, float (*z)(int, int)) {
  fss::DepthImage d;
  d.width = w;
  d.height = h;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d.z.push_back(z(x, y));
  return d;
}

// The analytic back-projection of pixel (u, v) at depth z.
glm::vec3 back_project(float u, float v, float z) {
  return {(u - kK.z) * z / kK.x, (v - kK.w) * z / kK.y, z};
}

}  // namespace

TEST(DepthMesh, SlopeMatchesTheAnalyticBackProjection) {
  // A plane tilted away from the camera: for a plane, 1 / Z is linear in the pixel
  // coordinates; here 1 / Z = 1 - 0.005 v (Z from 1 at the top row to 1.31 at the bottom).
  auto z_of = [](float v) { return 1.0f / (1.0f - 0.005f * v); };
  static auto z_static = z_of;
  const auto depth = make_depth(64, 48, [](int, int y) { return z_static(static_cast<float>(y)); });
  const fss::Mesh m = fss::depth_mesh(depth, kK, 3, 0.05f);
  const int gw = (64 - 1) / 3 + 1, gh = (48 - 1) / 3 + 1;
  ASSERT_EQ(m.positions.size(), static_cast<std::size_t>(gw * gh));
  EXPECT_EQ(m.triangle_count(), static_cast<std::size_t>(2 * (gw - 1) * (gh - 1)));
  float worst = 0.0f;
  for (int j = 0; j < gh; ++j)
    for (int i = 0; i < gw; ++i) {
      const glm::vec3 p = m.positions[j * gw + i];
      const glm::vec3 q = back_project(3.0f * i, 3.0f * j, z_of(3.0f * j));
      worst = std::max(worst, glm::length(p - q));
    }
  EXPECT_LT(worst, 1e-5f) << "world units (float round off)";
  // Every vertex normal is the plane's, facing the camera.
  const glm::vec3 a = back_project(0, 0, z_of(0)), b = back_project(60, 0, z_of(0)),
                  c = back_project(0, 45, z_of(45));
  glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
  if (glm::dot(n, a) > 0.0f) n = -n;
  for (std::size_t i = 0; i < m.normals.size(); ++i)
    ASSERT_GT(glm::dot(m.normals[i], n), 0.99999f) << i;
  // Triangles face the camera (counter-clockwise seen from the origin).
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const glm::vec3 p0 = m.positions[m.indices[t]], p1 = m.positions[m.indices[t + 1]],
                    p2 = m.positions[m.indices[t + 2]];
    ASSERT_LT(glm::dot(glm::cross(p1 - p0, p2 - p0), p0), 0.0f);
  }
}

TEST(DepthMesh, StepIsCutAtTheDiscontinuityOrKept) {
  // Left half at 1 m, right half at 2 m: a 100% jump between columns 31 and 32.
  const auto depth = make_depth(64, 48, [](int x, int) { return x < 32 ? 1.0f : 2.0f; });
  const fss::Mesh cut = fss::depth_mesh(depth, kK, 1, 0.05f);
  const fss::Mesh kept = fss::depth_mesh(depth, kK, 1, 0.0f);
  // One column of cells (47 rows, 2 triangles each) spans the step.
  EXPECT_EQ(kept.triangle_count(), static_cast<std::size_t>(2 * 63 * 47));
  EXPECT_EQ(cut.triangle_count(), static_cast<std::size_t>(2 * 63 * 47 - 2 * 47));
  for (std::size_t t = 0; t < cut.indices.size(); t += 3) {
    const float z0 = cut.positions[cut.indices[t]].z, z1 = cut.positions[cut.indices[t + 1]].z,
                z2 = cut.positions[cut.indices[t + 2]].z;
    ASSERT_TRUE(z0 == z1 && z1 == z2) << "a triangle spans the step";
  }
  // Both sides sit on their analytic planes.
  EXPECT_LT(glm::length(cut.positions[5 * 64 + 10] - back_project(10, 5, 1.0f)), 1e-5f);
  EXPECT_LT(glm::length(cut.positions[5 * 64 + 40] - back_project(40, 5, 2.0f)), 1e-5f);
}

TEST(DepthMesh, UnknownPixelsMakeHoles) {
  const auto depth = make_depth(16, 16, [](int x, int y) { return x == 8 && y == 8 ? 0.0f : 1.0f; });
  const fss::Mesh m = fss::depth_mesh(depth, {20, 20, 7.5f, 7.5f}, 1, 0.05f);
  // The unknown vertex removes the 6 triangles that use it (two diagonals through it).
  EXPECT_EQ(m.triangle_count(), static_cast<std::size_t>(2 * 15 * 15 - 6));
}

TEST(DepthImage, DisparityAndDepth16ConvertByTheirFormulas) {
  TempDir dir;
  cv::Mat disp(8, 10, CV_8U, cv::Scalar(40));
  disp.at<std::uint8_t>(2, 3) = 0;                    // a hole, filled from its neighbours
  disp.at<std::uint8_t>(4, 0) = 0;                    // a hole at the edge
  disp.at<std::uint8_t>(4, 1) = 0;
  disp.at<std::uint8_t>(6, 5) = 80;
  ASSERT_TRUE(cv::imwrite((dir.path() / "disp.png").string(), disp));
  fss::Receiver r;
  r.depth = dir.path() / "disp.png";
  r.depth_kind = fss::Receiver::DepthKind::Disparity;
  r.focal_length = 500.0f;
  r.baseline = 0.16f;
  r.disparity_offset = 10.0f;
  fss::DepthImage d = fss::load_depth_image(r, 0.0f);
  ASSERT_EQ(d.width, 10);
  EXPECT_NEAR(d.at(0, 0), 500.0f * 0.16f / (40.0f + 10.0f), 1e-6f);  // Z = f B / (d + doffs)
  EXPECT_NEAR(d.at(5, 6), 500.0f * 0.16f / (80.0f + 10.0f), 1e-6f);
  EXPECT_NEAR(d.at(3, 2), d.at(0, 0), 1e-6f);
  EXPECT_NEAR(d.at(0, 4), d.at(0, 0), 1e-6f);
  r.fill_holes = false;
  d = fss::load_depth_image(r, 0.0f);
  EXPECT_EQ(d.at(3, 2), 0.0f);

  cv::Mat mm(4, 4, CV_16U, cv::Scalar(1500));
  ASSERT_TRUE(cv::imwrite((dir.path() / "depth.png").string(), mm));
  fss::Receiver r16;
  r16.depth = dir.path() / "depth.png";
  r16.depth_kind = fss::Receiver::DepthKind::Depth16;
  r16.depth_scale = 0.001f;
  EXPECT_NEAR(fss::load_depth_image(r16, 0.0f).at(1, 1), 1.5f, 1e-6f);
}

TEST(DepthReceiver, LandsInTheWorldThroughTheCameraAndLinesUpWithPixels) {
  TempDir dir;
  // A 16-bit depth image at half the render size; a camera turned half around x so that the
  // world is y up (see docs/depth.md) and moved by tvec.
  cv::Mat mm(24, 32, CV_16U, cv::Scalar(2000));
  ASSERT_TRUE(cv::imwrite((dir.path() / "d.png").string(), mm));
  fss::Scene s;
  s.render.width = 64;
  s.render.height = 48;
  s.camera.intrinsics = kK;
  s.camera.rvec = {3.14159265f, 0.0f, 0.0f};
  s.camera.tvec = {0.0f, 0.0f, 0.5f};
  s.receiver.depth = dir.path() / "d.png";
  s.receiver.depth_kind = fss::Receiver::DepthKind::Depth16;
  s.receiver.depth_scale = 0.001f;
  s.receiver.stride = 1;
  const fss::Mesh mesh = fss::prepare_scene(s).receiver;
  ASSERT_FALSE(mesh.positions.empty());
  // x_cam = R X + t with R = diag(1, -1, -1): a point at camera depth 2 is at world z = -1.5
  // ... X = R^T (x_cam - t): z_world = -(2 - 0.5).
  for (const auto& p : mesh.positions) ASSERT_NEAR(p.z, -1.5f, 1e-4f);
  // Depth pixel (0, 0) is render pixel (0.5, 0.5): the scaled intrinsics put it back there.
  const glm::vec3 p = mesh.positions[0];
  const glm::vec3 cam(p.x, -p.y, -p.z + 0.5f);  // back into the camera frame
  EXPECT_NEAR(kK.x * cam.x / cam.z + kK.z, 0.5f, 1e-3f);
  EXPECT_NEAR(kK.y * cam.y / cam.z + kK.w, 0.5f, 1e-3f);
  for (const auto& n : mesh.normals) ASSERT_GT(n.z, 0.999f);  // towards the camera
}

TEST(DepthReceiver, BadInputIsAnInputErrorNamingTheFile) {
  TempDir dir;
  auto expect_error = [](const fss::Receiver& r, const std::string& what) {
    fss::Scene s;
    s.receiver = r;
    s.camera.intrinsics = kK;
    try {
      fss::prepare_scene(s);
      ADD_FAILURE() << "no error";
    } catch (const fss::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(r.depth.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  fss::Receiver r;
  r.depth = dir.path() / "missing.png";
  expect_error(r, "not found");
  std::ofstream(dir.path() / "corrupt.png") << "not a png at all";
  r.depth = dir.path() / "corrupt.png";
  expect_error(r, "cannot read");
  cv::Mat rgb(8, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  ASSERT_TRUE(cv::imwrite((dir.path() / "rgb.png").string(), rgb));
  r.depth = dir.path() / "rgb.png";
  expect_error(r, "single-channel");
  cv::Mat disp(8, 8, CV_8U, cv::Scalar(10));
  ASSERT_TRUE(cv::imwrite((dir.path() / "disp.png").string(), disp));
  r.depth = dir.path() / "disp.png";
  r.focal_length = 0.0f;
  {
    fss::Scene s;  // no focal length anywhere: the camera's fx is zero
    s.receiver = r;
    s.camera.intrinsics = glm::vec4(0.0f, 0.0f, 4.0f, 4.0f);
    EXPECT_THROW(fss::prepare_scene(s), fss::InputError);
    try {
      fss::prepare_scene(s);
    } catch (const fss::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("disp.png"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("focal"), std::string::npos) << e.what();
    }
  }
  // In a scene file: zero focal length is caught at its line.
  try {
    fss::parse_scene("[receiver]\ndepth = \"disp.png\"\nfocal_length = 0\n[[light]]\n",
                     "scene.toml", dir.path());
    ADD_FAILURE() << "no error";
  } catch (const fss::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.toml:3:16: receiver.focal_length"), std::string::npos)
        << e.what();
  }
}

TEST(DepthReceiver, SceneKeysParse) {
  TempDir dir;
  cv::Mat disp(8, 8, CV_8U, cv::Scalar(10));
  ASSERT_TRUE(cv::imwrite((dir.path() / "gt.png").string(), disp));
  const fss::Scene s = fss::parse_scene(R"(
[receiver]
depth = "gt.png"
depth_kind = "disparity"
depth_scale = 0.5
focal_length = 1200
baseline = 0.16
disparity_offset = 100
intrinsics = [600, 600, 3.5, 3.5]
stride = 3
max_depth_jump = 0.1
fill_holes = false
[[light]]
)", "scene.toml", dir.path());
  const auto& r = s.receiver;
  EXPECT_EQ(r.depth, dir.path() / "gt.png");
  EXPECT_EQ(r.depth_kind, fss::Receiver::DepthKind::Disparity);
  EXPECT_FLOAT_EQ(r.depth_scale, 0.5f);
  EXPECT_FLOAT_EQ(r.focal_length, 1200.0f);
  EXPECT_FLOAT_EQ(r.baseline, 0.16f);
  EXPECT_FLOAT_EQ(r.disparity_offset, 100.0f);
  ASSERT_TRUE(r.depth_intrinsics.has_value());
  EXPECT_FLOAT_EQ(r.depth_intrinsics->x, 600.0f);
  EXPECT_EQ(r.stride, 3);
  EXPECT_FLOAT_EQ(r.max_depth_jump, 0.1f);
  EXPECT_FALSE(r.fill_holes);
  EXPECT_THROW(fss::parse_scene("[receiver]\nstride = 2\n[[light]]\n", "s.toml", dir.path()),
               fss::InputError);  // depth keys without depth
}

// OpenCV's aloe pair: the ground truth disparity, read as OpenCV's samples read it (8-bit,
// disparity in pixels of this image, 0 unknown), warps the right view onto the left one.
TEST(AloeGroundTruth, DisparityScaleWarpsRightOntoLeft) {
  const fs::path dir = fs::path(FSS_SOURCE_DIR) / "data" / "photos";
  if (!fs::exists(dir / "aloeGT.png") || !fs::exists(dir / "aloeR.jpg"))
    GTEST_SKIP() << "data/photos/aloe* missing (scripts/setup.sh)";
  const cv::Mat gt = cv::imread((dir / "aloeGT.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat L = cv::imread((dir / "aloeL.jpg").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat R = cv::imread((dir / "aloeR.jpg").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(gt.size(), L.size());
  ASSERT_EQ(gt.type(), CV_8U);
  // Mean absolute difference of L(x, y) and R(x - s d, y) over known pixels, for scales s.
  auto error = [&](float s) {
    double sum = 0.0;
    long n = 0;
    for (int y = 0; y < gt.rows; ++y)
      for (int x = 0; x < gt.cols; ++x) {
        const int d = gt.at<std::uint8_t>(y, x);
        const int xr = static_cast<int>(std::lround(x - s * d));
        if (d == 0 || xr < 0) continue;
        sum += std::abs(int(L.at<std::uint8_t>(y, x)) - int(R.at<std::uint8_t>(y, xr)));
        ++n;
      }
    return sum / std::max(n, 1L);
  };
  const double e1 = error(1.0f), e_half = error(0.5f), e2 = error(2.0f);
  std::printf("  aloeGT %dx%d, mean |L - warped R|: scale 0.5 %.2f, 1 %.2f, 2 %.2f grey levels\n",
              gt.cols, gt.rows, e_half, e1, e2);
  EXPECT_LT(e1, e_half);
  EXPECT_LT(e1, e2);
}
