// The plane receiver at half resolution (render.coarse_receiver, docs/rendering.md): the
// interpolated pixels agree with the technique run on every pixel, the ends stay exact, and
// it runs only where it spares anything.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <fmt/format.h>

#include "fss/renderer.h"
#include "test_util.h"

namespace {

// A sphere over the plane under a wide light, seen from above and aside in perspective (the
// half-resolution pass intersects the camera's rays with the plane), with a penumbra tens of
// pixels wide around a contact-free umbra.
fss::Scene penumbra_scene(const std::string& technique, bool coarse, int width = 160,
                          int height = 160) {
  fss::Scene s = fss::test::sphere_wide_penumbra(160, technique);
  s.render.width = width;
  s.render.height = height;
  s.render.coarse_receiver = coarse;
  return s;
}

}  // namespace

// Same scene, half resolution on and off: on the receiver the two differ by little anywhere
// (the four samples around an interpolated pixel differ by at most 1/16, and the pixel's own
// answer lies among theirs but for the steps of 16 averaged maps, 1/16 each, which the
// interpolation smooths: 0.047 measured for sampled, 0.013 for fuzzy), very little on average
// (0.0014 and 0.0003), and not at all where the per-pixel technique is exactly lit or exactly
// umbra with the same answer all around. Odd sizes too, where the half-resolution picture is
// half a texel wider than half the picture.
TEST(CoarseReceiver, AgreesWithThePerPixelTechniqueAndKeepsTheEnds) {
  fss::test::gl_context();
  struct Case {
    const char* technique;
    int width, height;
  };
  for (const Case& c : {Case{"fuzzy", 160, 160}, Case{"sampled", 160, 160}, Case{"fuzzy:4", 160, 160},
                        Case{"fuzzy", 161, 159}, Case{"sampled", 161, 159}}) {
    const std::string technique = fmt::format("{} {}x{}", c.technique, c.width, c.height);
    const bool four = std::string(c.technique) == "fuzzy:4";
    fss::Scene s_on = penumbra_scene(four ? "fuzzy" : c.technique, true, c.width, c.height);
    fss::Scene s_off = penumbra_scene(four ? "fuzzy" : c.technique, false, c.width, c.height);
    if (four) s_on.lights[0].parts = s_off.lights[0].parts = 4;
    fss::Renderer on(s_on), off(s_off);
    const fss::Frame a = on.render(), b = off.render();
    EXPECT_TRUE(on.stats().coarse_receiver) << technique;
    EXPECT_FALSE(off.stats().coarse_receiver) << technique;
    const int w = a.width, h = a.height;
    double sum = 0.0;
    float worst = 0.0f;
    int penumbra = 0, ends = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        // The receiver's pixels only (mask 1, and not the sphere: the objects never run coarse;
        // the sphere's pixels are the same in both).
        if (!b.mask[i]) continue;
        const float d = std::abs(a.shadow[i] - b.shadow[i]);
        worst = std::max(worst, d);
        sum += double(d) * d;
        if (b.shadow[i] > 0.0f && b.shadow[i] < 1.0f) ++penumbra;
        // An end with the same end within 3 pixels all round.
        if (b.shadow[i] != 0.0f && b.shadow[i] != 1.0f) continue;
        bool same = x >= 3 && y >= 3 && x + 3 < w && y + 3 < h;
        for (int dy = -3; same && dy <= 3; ++dy)
          for (int dx = -3; same && dx <= 3; ++dx)
            same = b.shadow[i + dy * w + dx] == b.shadow[i] && b.mask[i + dy * w + dx];
        if (!same) continue;
        ++ends;
        EXPECT_EQ(a.shadow[i], b.shadow[i]) << technique << " at " << x << "," << y;
        EXPECT_EQ(a.visibility[i], b.visibility[i]) << technique << " at " << x << "," << y;
      }
    const double rms = std::sqrt(sum / (w * h));
    std::printf("%s: %d penumbra pixels, %d ends, largest difference %.4f, rms %.5f\n", technique.c_str(),
                penumbra, ends, worst, rms);
    EXPECT_GT(penumbra, 1000) << technique;  // a penumbra wide enough to interpolate across
    EXPECT_GT(ends, 2000) << technique;
    EXPECT_LT(worst, 1.0f / 16.0f + 0.01f) << technique;
    EXPECT_LT(rms, 0.004) << technique;
    // The default's penumbra has no steps, so the interpolation is off only by its curvature
    // (0.013 and rms 0.0003 to 0.0004 measured, odd sizes included). A lookup that drifted
    // half a texel over an odd width made 0.036 and 0.0008.
    if (std::string(c.technique).rfind("fuzzy", 0) == 0) {
      EXPECT_LT(worst, 0.025f) << technique;
      EXPECT_LT(rms, 0.0006) << technique;
    }
  }
}

// It runs where the technique is dearer than a few lookups a point and the receiver is a plane
// whose shadow is not kept: not for hard shadows, not with the key off, not while the maps are
// reused (the receiver's texture answers then); for the default fuzzy with 4 parts as with 16.
TEST(CoarseReceiver, RunsOnlyWhereItSparesWork) {
  fss::test::gl_context();
  {
    fss::Renderer r(penumbra_scene("hard", true));
    r.render();
    EXPECT_FALSE(r.stats().coarse_receiver);
  }
  {
    fss::Scene s = penumbra_scene("fuzzy", true);
    s.lights[0].parts = 4;
    fss::Renderer r(s);
    r.render();
    EXPECT_TRUE(r.stats().coarse_receiver);
  }
  {
    fss::Renderer r(penumbra_scene("fuzzy", true));
    r.render();
    EXPECT_TRUE(r.stats().coarse_receiver);
    r.render();  // the maps reused: the receiver's cache
    EXPECT_EQ(r.stats().shadow_passes, 1u);
    EXPECT_FALSE(r.stats().coarse_receiver);
  }
}

// With the objects shaded deferred their G-buffer is drawn first, and the half-resolution
// samples skip every sample whose four pixels show only objects (renderer.cpp, coarse_pass).
// A receiver pixel beside a skipped sample runs the technique itself: the shadow may differ
// from a frame that interpolated there by what the interpolation differs from the technique
// (the bound of the test above), never at an exact end.
TEST(CoarseReceiver, SamplesOnlyObjectsShowAreSkipped) {
  fss::test::gl_context();
  for (const char* technique : {"fuzzy", "sampled"}) {
    // Seen from the side, the sphere hides part of its penumbra.
    fss::Scene s_on = penumbra_scene(technique, true);
    fss::test::view_sphere_from_the_side(s_on);
    // The objects' own samples off (test_coarse_objects.cpp): only the receiver's compare.
    s_on.render.coarse_objects = false;
    fss::Scene s_off = s_on;
    s_off.render.deferred_objects = false;
    fss::Renderer on(s_on), off(s_off);
    const fss::Frame a = on.render(), b = off.render();
    ASSERT_TRUE(on.stats().deferred_objects) << technique;
    ASSERT_FALSE(off.stats().deferred_objects) << technique;
    ASSERT_TRUE(on.stats().coarse_receiver && off.stats().coarse_receiver) << technique;
    ASSERT_EQ(a.mask, b.mask) << technique;
    float worst = 0.0f;
    int differ = 0, ends_moved = 0;
    for (std::size_t i = 0; i < a.shadow.size(); ++i) {
      if (!b.mask[i]) continue;
      const float d = std::abs(a.shadow[i] - b.shadow[i]);
      worst = std::max(worst, d);
      differ += d > 0.0f;
      ends_moved += (b.shadow[i] == 0.0f || b.shadow[i] == 1.0f) && d > 0.0f;
    }
    std::printf("%s: %d pixels differ, by at most %.4f\n", technique, differ, worst);
    // Skipped samples there were: pixels beside them ran the technique (measured: 6 for fuzzy,
    // 4 for sampled), each within the agreement bound of the test above.
    EXPECT_GT(differ, 0) << technique;
    EXPECT_LT(worst, 1.0f / 16.0f + 0.01f) << technique;
    EXPECT_EQ(ends_moved, 0) << technique;
  }
}
