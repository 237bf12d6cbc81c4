// PCSS: the penumbra widens as the blocker rises above the receiver (Fernando 2005).
#include <gtest/gtest.h>

#include "fss/error.h"
#include "fss/renderer.h"
#include "fss/technique.h"
#include "test_util.h"

namespace fss {
namespace {

int penumbra_pixels(float height, const std::string& technique = "pcss",
                    const Parameters& options = {"render", {}}) {
  test::gl_context();
  Scene s = test::sphere_over_plane(96, height, 0.2f, 0.6f, 16, technique);
  s.render.shadow_map_size = 512;
  s.render.technique_options = options;
  Frame f = Renderer(s).render();
  int n = 0;
  for (std::size_t i = 0; i < f.shadow.size(); ++i) {
    glm::vec3 P = test::plane_point(static_cast<int>(i % 96), static_cast<int>(i / 96), 96);
    if (glm::length(glm::vec2(P.x, P.z)) < 0.2f * 1.05f) continue;  // receiver pixels only
    n += f.shadow[i] > 0.02f && f.shadow[i] < 0.98f;
  }
  return n;
}

TEST(Pcss, PenumbraGrowsWithBlockerReceiverDistance) {
  const int low = penumbra_pixels(0.35f), mid = penumbra_pixels(0.7f), high = penumbra_pixels(1.05f);
  std::printf("pcss penumbra pixels at heights 0.35, 0.7, 1.05: %d %d %d\n", low, mid, high);
  // Similar triangles: width = (d_r - d_b) / d_b * w_light, about 0.13 m at 0.35 m up and
  // 0.66 m at 1.05 m (light 2 m up, 0.6 m wide); ask for a clear 1.3x at each step.
  EXPECT_GT(low, 20);
  EXPECT_GT(mid, 1.3 * low);
  EXPECT_GT(high, 1.3 * mid);
}

// Each technique reads its own options: pcf_radius set in code reaches "pcf" (its kernel
// widens the filtered edge), and a bad value is refused by the technique itself.
TEST(TechniqueOptions, PcfReadsItsOwnRadius) {
  Parameters narrow("render", {}), wide("render", {});
  narrow.set("pcf_radius", 0.5);
  wide.set("pcf_radius", 6.0);
  const int n = penumbra_pixels(0.7f, "pcf", narrow), w = penumbra_pixels(0.7f, "pcf", wide);
  std::printf("pcf penumbra pixels at radius 0.5 and 6 texels: %d %d\n", n, w);
  EXPECT_GT(w, 2 * n);
  Parameters bad("render", {});
  bad.set("pcf_radius", -1.0);
  EXPECT_THROW(check_technique_parameters(bad), InputError);
  Parameters typo("render", {});
  typo.set("pcf_radus", 1.0);
  EXPECT_THROW(check_technique_parameters(typo), InputError);
}

}  // namespace
}  // namespace fss
