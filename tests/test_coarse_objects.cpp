// The objects at half resolution (render.coarse_objects, docs/rendering.md): while they are
// shaded deferred, their technique runs first at half resolution from their G-buffer and each
// object pixel interpolates the samples on its own surface where they agree. The interpolated
// pixels stay close to the technique run on every pixel, exact ends away from a penumbra stay
// exact, the receiver does not change, and it runs only where it spares anything.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "fss/renderer.h"
#include "test_util.h"

namespace {

// The sphere seen from the side (its lit top, its self-shadowed underside and the terminator's
// penumbra between them) beside CGAL's bunny, an open scan with creases and silhouettes over
// one another, under a wide light.
fss::Scene objects_scene(const std::string& technique, bool coarse, int size = 192) {
  fss::Scene s = fss::test::sphere_over_plane(size, 0.45f, 0.25f, 0.8f, 16, technique);
  fss::test::view_sphere_from_the_side(s);
  s.camera.target = {0.0f, 0.3f, 0.0f};
  fss::Object bunny;
  bunny.mesh = fss::test::data_dir() / "meshes" / "bunny00.off";
  bunny.fit_height = 0.4f;
  bunny.position = {0.35f, 0.0f, -0.3f};
  s.objects.push_back(bunny);
  s.render.coarse_objects = coarse;
  return s;
}

}  // namespace

// Same scene, the objects' samples on and off. An object pixel that interpolates lies between
// samples that differ by at most 1/4 (kObjectCoarseTolerance), while the technique's own
// answer there carries its per-pixel noise, which the interpolation averages: the two differ
// by more than on the plane (measured over the object pixels: largest 0.20 with 16 parts and
// 0.22 with 9, rms 0.015 and 0.019; against the reference the objects' errors move by -0.003 to +0.0003,
// docs/rendering.md). A pixel exactly lit or exactly umbra with the same answer within 3
// pixels all round keeps it, visibility too; the receiver's pixels are the same to the bit.
TEST(CoarseObjects, AgreesWithThePerPixelTechniqueAndKeepsTheEnds) {
  fss::test::gl_context();
  for (const int parts : {16, 9}) {
    fss::Scene s_on = objects_scene("fuzzy", true), s_off = objects_scene("fuzzy", false);
    s_on.lights[0].parts = s_off.lights[0].parts = parts;
    fss::Renderer on(s_on), off(s_off);
    const fss::Frame a = on.render(), b = off.render();
    ASSERT_TRUE(on.stats().deferred_objects && off.stats().deferred_objects) << parts;
    EXPECT_TRUE(on.stats().coarse_objects) << parts;
    EXPECT_FALSE(off.stats().coarse_objects) << parts;
    ASSERT_EQ(a.mask, b.mask) << parts;
    ASSERT_EQ(a.transmittance, b.transmittance) << parts;
    const int w = a.width, h = a.height;
    double sum = 0.0;
    float worst = 0.0f;
    int objects = 0, differ = 0, ends = 0, receiver_moved = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        if (!b.mask[i]) continue;
        const float d = std::abs(a.shadow[i] - b.shadow[i]);
        // An object covers the pixel where none of the photo shows through.
        if (b.transmittance[i] != 0) {
          receiver_moved += d > 0.0f;
          continue;
        }
        ++objects;
        differ += d > 0.0f;
        worst = std::max(worst, d);
        sum += double(d) * d;
        if (b.shadow[i] != 0.0f && b.shadow[i] != 1.0f) continue;
        bool same = x >= 3 && y >= 3 && x + 3 < w && y + 3 < h;
        for (int dy = -3; same && dy <= 3; ++dy)
          for (int dx = -3; same && dx <= 3; ++dx) {
            const std::size_t j = i + dy * w + dx;
            same = b.shadow[j] == b.shadow[i] && b.mask[j] && b.transmittance[j] == 0;
          }
        if (!same) continue;
        ++ends;
        EXPECT_EQ(a.shadow[i], b.shadow[i]) << parts << " parts at " << x << "," << y;
        EXPECT_EQ(a.visibility[i], b.visibility[i]) << parts << " parts at " << x << "," << y;
      }
    const double rms = std::sqrt(sum / std::max(objects, 1));
    std::printf("%d parts: %d object pixels, %d differ, %d ends, largest difference %.4f, rms %.5f\n",
                parts, objects, differ, ends, worst, rms);
    EXPECT_GT(objects, 3000) << parts;
    EXPECT_GT(differ, 300) << parts;  // the samples did answer pixels
    EXPECT_GT(ends, 1000) << parts;
    EXPECT_EQ(receiver_moved, 0) << parts;
    EXPECT_LT(worst, 0.3f) << parts;
    EXPECT_LT(rms, 0.03) << parts;
  }
}

// It runs for a technique dearer than 1024 lookups a point (the default fuzzy with 16 parts:
// 2048), with the maps fresh and the objects shaded deferred: not for the default with 4 parts
// (512), nor sampled (16 with 16 parts), not with the key off, not while the maps are reused
// (the objects read their caches then).
TEST(CoarseObjects, RunsOnlyWhereItSparesAnything) {
  fss::test::gl_context();
  {
    fss::Renderer r(objects_scene("sampled", true, 96));
    r.render();
    EXPECT_TRUE(r.stats().deferred_objects);
    EXPECT_FALSE(r.stats().coarse_objects);
  }
  {
    fss::Scene s = objects_scene("fuzzy", true, 96);
    s.lights[0].parts = 4;
    fss::Renderer r(s);
    r.render();
    EXPECT_TRUE(r.stats().deferred_objects);
    EXPECT_FALSE(r.stats().coarse_objects);
  }
  {
    fss::Renderer r(objects_scene("fuzzy", false, 96));
    r.render();
    EXPECT_FALSE(r.stats().coarse_objects);
  }
  {
    fss::Renderer r(objects_scene("fuzzy", true, 96));
    r.render();
    EXPECT_TRUE(r.stats().coarse_objects);
    r.render();  // the maps reused
    EXPECT_FALSE(r.stats().coarse_objects);
  }
}
