// RMSE and SSIM on images whose values are known.
#include <cmath>

#include <gtest/gtest.h>

#include "fss/tools/eval.h"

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
