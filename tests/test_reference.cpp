// The ray-traced reference against an independent computation of the blocked fraction.
#include <cmath>

#include <gtest/gtest.h>

#include "fss/error.h"
#include "fss/tools/reference.h"
#include "fss/technique.h"
#include "techniques/technique.h"
#include "test_util.h"

namespace fss {
namespace {

// Fraction of the square light (centre (0, 2, 0), side `side`) that the analytic sphere hides
// from P: midpoint quadrature over a k x k grid of the light, exact segment-sphere tests. It
// shares nothing with the reference (no Embree, no tessellation, no stratified jitter).
double exact_blocked(const glm::vec3& P, float side, const glm::vec3& c, float r, int k = 120) {
  int blocked = 0;
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      glm::vec3 L{(-0.5f + (i + 0.5f) / k) * side, 2.0f, (-0.5f + (j + 0.5f) / k) * side};
      blocked += test::segment_hits_sphere(P, L, c, r);
    }
  return double(blocked) / (double(k) * k);
}

TEST(Reference, SphereOverPlaneMatchesExactBlockedFraction) {
  const int size = 48;
  const float height = 0.6f, radius = 0.3f, side = 0.8f;
  Scene s = test::sphere_over_plane(size, height, radius, side, 16, "reference");
  s.render.reference_samples = 256;
  Frame f = render_reference(s, {.samples = std::nullopt, .seed = 1, .progress = false});
  const glm::vec3 c{0.0f, height, 0.0f};
  double sum = 0.0;
  int n = 0, penumbra = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      glm::vec3 P = test::plane_point(x, y, size);
      // Receiver pixels only: the camera looks straight down, so the sphere covers |P.xz| < r.
      if (glm::length(glm::vec2(P.x, P.z)) < radius * 1.05f) continue;
      const std::size_t i = static_cast<std::size_t>(y) * size + x;
      ASSERT_EQ(f.mask[i], 1);
      const double e = exact_blocked(P, side, c, radius);
      sum += (f.shadow[i] - e) * (f.shadow[i] - e);
      ++n;
      penumbra += e > 0.0 && e < 1.0;
      EXPECT_NEAR(f.visibility[i], 1.0f - f.shadow[i], 1e-6f);
    }
  const double rmse = std::sqrt(sum / n);
  std::printf("reference vs exact blocked fraction: RMSE %.5f over %d pixels (%d penumbra)\n", rmse, n, penumbra);
  EXPECT_GT(penumbra, 100);  // the test measures a real penumbra
  EXPECT_LT(rmse, 0.01);
}

TEST(Reference, PointLightIsExactAndDeterministic) {
  const int size = 40;
  Scene s = test::sphere_over_plane(size, 0.6f, 0.3f, 0.8f, 16, "reference");
  s.lights[0].type = Light::Type::Point;
  ReferenceOptions o;
  o.samples = 8;
  o.progress = false;
  Frame a = render_reference(s, o), b = render_reference(s, o);
  EXPECT_EQ(a.shadow, b.shadow);
  EXPECT_EQ(a.composite, b.composite);
  int wrong = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      glm::vec3 P = test::plane_point(x, y, size);
      if (glm::length(glm::vec2(P.x, P.z)) < 0.3f * 1.05f) continue;
      const bool hit = test::segment_hits_sphere(P, {0.0f, 2.0f, 0.0f}, {0.0f, 0.6f, 0.0f}, 0.3f);
      const float sh = a.shadow[static_cast<std::size_t>(y) * size + x];
      EXPECT_TRUE(sh == 0.0f || sh == 1.0f);
      // Pixels within a tessellation facet of the silhouette may differ.
      wrong += (sh == 1.0f) != hit;
    }
  EXPECT_LE(wrong, 4);
}

TEST(Reference, IsARendererOfItsOwnNotAGpuTechnique) {
  // A scene may ask for it ([render] technique = "reference"); the GPU renderer refuses it
  // with a message pointing at the reference renderer, and no technique is registered for it.
  EXPECT_FALSE(is_technique("reference"));
  Scene s = parse_scene("[render]\ntechnique = \"reference\"\n[[light]]\n", "scene.toml", ".");
  EXPECT_EQ(s.render.technique, "reference");
  try {
    make_technique("reference", s.render.technique_options);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fss::render_reference"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fss
