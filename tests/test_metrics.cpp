// RMSE and SSIM on images whose values are known.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "fss/tools/eval.h"
#include "eval/eval_internal.h"

namespace fss {
namespace {

TEST(Metrics, IdenticalImagesHaveZeroErrorAndUnitSsim) {
  const int w = 32, h = 24;
  std::vector<float> a(w * h);
  for (int i = 0; i < w * h; ++i) a[i] = 0.5f + 0.5f * std::sin(0.37f * i);
  EXPECT_DOUBLE_EQ(rmse(a, a), 0.0);
  EXPECT_NEAR(ssim(a, a, w, h), 1.0, 1e-12);
}

TEST(Metrics, ConstantOffsetGivesItsRmseAndSsim) {
  const int w = 32, h = 24;
  std::vector<float> a(w * h, 0.5f), b(w * h, 0.6f);
  EXPECT_NEAR(rmse(a, b), 0.1, 1e-6);
  // Flat images: the contrast-structure term is C2 / C2 = 1, so SSIM is the luminance term
  // (2 mu_x mu_y + C1) / (mu_x^2 + mu_y^2 + C1) with C1 = 0.01^2 (Wang et al. 2004, eq. 13).
  const double C1 = 1e-4, expected = (2 * 0.5 * 0.6 + C1) / (0.25 + 0.36 + C1);
  EXPECT_NEAR(ssim(a, b, w, h), expected, 1e-6);
}

TEST(Metrics, MaskAndPenumbraSelectPixels) {
  Frame ref;
  ref.width = 4;
  ref.height = 1;
  ref.shadow = {0.0f, 0.5f, 1.0f, 0.25f};
  ref.mask = {1, 1, 1, 0};
  std::vector<float> test = {0.1f, 0.5f, 0.7f, 0.9f};
  ShadowMetrics m = compare_shadow(ref, test);
  EXPECT_EQ(m.pixels, 3u);
  EXPECT_EQ(m.penumbra_pixels, 1u);
  EXPECT_NEAR(m.rmse, std::sqrt((0.01 + 0.0 + 0.09) / 3.0), 1e-6);
  EXPECT_NEAR(m.penumbra_rmse, 0.0, 1e-7);
  EXPECT_NEAR(m.max_error, 0.3, 1e-6);
}

TEST(Metrics, ReceiverAndObjectSplitCountsEachPixelOnce) {
  Frame ref;
  ref.width = 5;
  ref.height = 1;
  ref.shadow = {0.0f, 0.5f, 0.5f, 1.0f, 0.5f};
  ref.mask = {1, 1, 1, 1, 0};
  ref.receiver = {1, 1, 0, 0, 1};  // the last is outside the mask: counted nowhere
  std::vector<float> test = {0.1f, 0.3f, 0.6f, 1.0f, 0.0f};
  ShadowMetrics m = compare_shadow(ref, test);
  EXPECT_EQ(m.pixels, 4u);
  EXPECT_EQ(m.receiver.pixels, 2u);
  EXPECT_EQ(m.object.pixels, 2u);
  EXPECT_EQ(m.receiver.penumbra_pixels, 1u);
  EXPECT_EQ(m.object.penumbra_pixels, 1u);
  EXPECT_NEAR(m.receiver.rmse, std::sqrt((0.01 + 0.04) / 2.0), 1e-6);
  EXPECT_NEAR(m.receiver.penumbra_rmse, 0.2, 1e-6);
  EXPECT_NEAR(m.object.rmse, std::sqrt(0.01 / 2.0), 1e-6);
  EXPECT_NEAR(m.object.penumbra_rmse, 0.1, 1e-6);
  EXPECT_NEAR(m.penumbra_rmse, std::sqrt((0.04 + 0.01) / 2.0), 1e-6);
  // Without a receiver mask nothing is split.
  ref.receiver.clear();
  m = compare_shadow(ref, test);
  EXPECT_EQ(m.receiver.pixels + m.object.pixels, 0u);
  EXPECT_EQ(m.pixels, 4u);
}

TEST(Metrics, ReferenceNoiseIsTheDifferenceOverRootTwo) {
  Frame a;
  a.width = 2;
  a.height = 1;
  a.shadow = {0.5f, 0.25f};
  a.mask = {1, 1};
  a.receiver = {1, 0};
  Frame b = a;
  b.shadow = {0.6f, 0.25f};
  ShadowMetrics n = reference_noise(a, b);
  EXPECT_NEAR(n.receiver.penumbra_rmse, 0.1 / std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(n.object.penumbra_rmse, 0.0, 1e-7);
  EXPECT_NEAR(n.penumbra_rmse, std::sqrt(0.01 / 2.0) / std::sqrt(2.0), 1e-6);
}

TEST(Metrics, CachedFrameKeepsTheReceiverMask) {
  Frame f;
  f.width = 3;
  f.height = 1;
  f.composite.assign(9, 7);
  f.shadow = {0.0f, 0.5f, 1.0f};
  f.visibility = {1.0f, 0.5f, 0.0f};
  f.distance = {1.0f, 0.3f, 0.2f};
  f.mask = {1, 1, 0};
  f.receiver = {0, 1, 0};
  const auto path = std::filesystem::temp_directory_path() / "fss_test_metrics_frame.bin";
  write_frame(path, f, "k");
  Frame g;
  ASSERT_TRUE(read_frame(path, "k", g));
  EXPECT_EQ(g.receiver, f.receiver);
  EXPECT_EQ(g.shadow, f.shadow);
  EXPECT_FALSE(read_frame(path, "other", g));
  std::filesystem::remove(path);
}

TEST(Metrics, TechniqueSpecs) {
  TechniqueSpec t = parse_technique_spec("fuzzy:16@fis/fitted.fll");
  EXPECT_EQ(t.name, "fuzzy");
  EXPECT_EQ(t.parts, 16);
  EXPECT_EQ(t.fis, "fis/fitted.fll");
  EXPECT_EQ(parse_technique_spec("pcss").parts, 0);
  EXPECT_ANY_THROW(parse_technique_spec("sampled:0"));
  EXPECT_ANY_THROW(parse_technique_spec("nope"));
  EXPECT_ANY_THROW(parse_technique_spec("reference"));
}

}  // namespace
}  // namespace fss
