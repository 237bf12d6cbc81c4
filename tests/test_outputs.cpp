// Output files by extension (fss/outputs/outputs.h): .png and .exr in any case, every other
// name refused before anything is written; EXRs read back by OpenCV with the Frame's values.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fss/error.h"
#include "fss/outputs/outputs.h"
#include "fss/renderer.h"
#include "test_util.h"

namespace fss {
namespace {

namespace fs = std::filesystem;

// OpenCV reads EXR only with its codec enabled (see outputs.cpp); this process reads them too.
const bool kExrEnabled = ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0) == 0;

// IEC 61966-2-1's sRGB decoding, in double, independent of the writer's table.
double srgb_decode(int v) {
  const double c = v / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// A real render: a sphere's soft shadow on a plane, with lit, penumbra and umbra pixels.
const Frame& rendered_frame() {
  static const Frame frame = [] {
    test::gl_context();
    // The paper's system: its hard umbra (no part seen) shows beside the sphere from above, so
    // the frame has all three regions (the default smooth_visibility system is exactly 1 only
    // in the true umbra, which the sphere hides in this view).
    Scene s = test::sphere_over_plane(64, 0.5f, 0.3f, 0.6f, 16, "fuzzy");
    s.render.technique_options.set("fis", "paper");
    Renderer r(s);
    return r.render();
  }();
  return frame;
}

double max_abs_diff(const cv::Mat& m, const std::vector<float>& values) {
  double worst = 0.0;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      worst = std::max(worst, std::abs(static_cast<double>(m.at<float>(y, x)) -
                                       values[static_cast<std::size_t>(y) * m.cols + x]));
  return worst;
}

TEST(OutputName, ExtensionDecidesTheFormatInAnyCase) {
  EXPECT_EQ(check_output_name("-o", "a/b.png", OutputKind::Composite), ImageFormat::Png);
  EXPECT_EQ(check_output_name("-o", "b.PNG", OutputKind::Composite), ImageFormat::Png);
  EXPECT_EQ(check_output_name("-o", "b.exr", OutputKind::Composite), ImageFormat::Exr);
  EXPECT_EQ(check_output_name("--aov shadow", "b.Exr", OutputKind::Aov), ImageFormat::Exr);
}

TEST(OutputName, AnythingElseIsOneMessageNamingOptionFileAndExtensions) {
  for (const char* name : {"x.jpg", "x", "x.png.jpg", "x.tiff", ".exr"}) {
    try {
      check_output_name("--aov shadow", name, OutputKind::Aov);
      ADD_FAILURE() << name << " accepted";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("--aov shadow"), std::string::npos) << msg;
      EXPECT_NE(msg.find(name), std::string::npos) << msg;
      EXPECT_NE(msg.find(".png or .exr"), std::string::npos) << msg;
    }
  }
}

TEST(OutputFiles, ExrAovsHoldTheFramesFloats) {
  ASSERT_TRUE(kExrEnabled);
  const Frame& f = rendered_frame();
  test::TempDir dir("fss_outputs");
  struct Aov {
    const char* name;
    const std::vector<float>* values;
  };
  for (const Aov& a : {Aov{"shadow", &f.shadow}, Aov{"visibility", &f.visibility},
                       Aov{"distance", &f.distance}}) {
    const fs::path file = dir / (std::string(a.name) + ".exr");
    write_aov(f, a.name, file);
    cv::Mat m = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(m.type(), CV_32FC1) << a.name;
    ASSERT_EQ(m.cols, f.width);
    ASSERT_EQ(m.rows, f.height);
    const double err = max_abs_diff(m, *a.values);
    EXPECT_LE(err, 1e-6) << a.name;  // FLOAT EXR, lossless: expected 0
    RecordProperty(std::string(a.name) + "_max_error", fmt::format("{:.3g}", err));
  }
  // The shadow is really there: lit, penumbra and umbra pixels (so the test compares values
  // that vary, not a constant image).
  int regions[3] = {0, 0, 0};
  for (std::size_t i = 0; i < f.mask.size(); ++i)
    if (f.mask[i]) ++regions[f.region(i)];
  EXPECT_GT(regions[0], 0);
  EXPECT_GT(regions[1], 0);
  EXPECT_GT(regions[2], 0);

  // region as 0, 1, 2 and mask as 0, 1, exactly.
  write_aov(f, "region", dir / "region.EXR");
  write_aov(f, "mask", dir / "mask.exr");
  cv::Mat region = cv::imread((dir / "region.EXR").string(), cv::IMREAD_UNCHANGED);
  cv::Mat mask = cv::imread((dir / "mask.exr").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(region.type(), CV_32FC1);
  ASSERT_EQ(mask.type(), CV_32FC1);
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * f.width + x;
      ASSERT_EQ(mask.at<float>(y, x), f.mask[i] ? 1.0f : 0.0f);
      ASSERT_EQ(region.at<float>(y, x), f.mask[i] ? static_cast<float>(f.region(i)) : 0.0f);
    }
}

TEST(OutputFiles, ExrCompositeIsTheLinearDecodeOfTheSrgbComposite) {
  ASSERT_TRUE(kExrEnabled);
  const Frame& f = rendered_frame();
  test::TempDir dir("fss_outputs");
  write_composite(f, dir / "c.exr");
  cv::Mat m = cv::imread((dir / "c.exr").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(m.type(), CV_32FC3);
  ASSERT_EQ(m.cols, f.width);
  ASSERT_EQ(m.rows, f.height);
  double err = 0.0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const int srgb = f.composite[(static_cast<std::size_t>(y) * f.width + x) * 3 + c];
        // OpenCV's channel order is BGR.
        err = std::max(err, std::abs(m.at<cv::Vec3f>(y, x)[2 - c] - srgb_decode(srgb)));
      }
  EXPECT_LE(err, 1e-6);  // float rounding of the decode only
  RecordProperty("composite_max_error", fmt::format("{:.3g}", err));

  // The PNG of the same frame is the 8-bit sRGB composite itself.
  write_composite(f, dir / "c.png");
  cv::Mat png = cv::imread((dir / "c.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_8UC3);
  cv::cvtColor(png, png, cv::COLOR_BGR2RGB);
  EXPECT_TRUE(std::equal(f.composite.begin(), f.composite.end(), png.data));
}

TEST(OutputFiles, RefusedNameWritesNothingAndKeepsAnExistingFile) {
  const Frame& f = rendered_frame();
  test::TempDir dir("fss_outputs");
  const fs::path keep = dir / "keep.jpg";
  std::ofstream(keep) << "precious";
  EXPECT_THROW(write_composite(f, keep), InputError);
  EXPECT_THROW(write_aov(f, "shadow", keep), InputError);
  EXPECT_THROW(write_aov(f, "mask", dir / "new.tif"), InputError);
  std::ifstream in(keep);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");
  int files = 0;
  for ([[maybe_unused]] auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);  // keep.jpg alone: no new file, no temporary left beside it
}

}  // namespace
}  // namespace fss
