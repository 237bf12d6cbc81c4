// The GPU renderer against exact computations: per-part visibility of a sphere over a plane,
// the blocked fraction of a wide light, region classification, the fuzzy table on the GPU,
// both layered paths, and exact compositing over a photograph. Headless (llvmpipe on CI).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "fss/fuzzy.h"
#include "fss/lights.h"
#include "fss/renderer.h"
#include "test_util.h"

namespace fss {
namespace {

using test::plane_point;
using test::segment_hits_sphere;
using test::sphere_over_plane;

// Exact number of parts of `scene`'s light seen from plane point P (ray-sphere per part).
int exact_visible_parts(const Scene& scene, const glm::vec3& P, int samples) {
  const glm::vec3 c = scene.objects[0].position;
  const float r = scene.objects[0].radius;
  int m = 0;
  for (const LightPart& part : split_lights(scene.lights, samples))
    if (!segment_hits_sphere(P, part.position, c, r)) ++m;
  return m;
}

// Fraction of the light's area blocked, by a 64 x 64 midpoint rule over the rectangle
// (independent of the renderer's 16 x 16 parts).
double exact_blocked_fraction(const Scene& scene, const glm::vec3& P) {
  const Light& l = scene.lights[0];
  const glm::vec3 c = scene.objects[0].position;
  const float r = scene.objects[0].radius;
  constexpr int K = 64;
  int blocked = 0;
  for (int j = 0; j < K; ++j)
    for (int i = 0; i < K; ++i) {
      glm::vec3 q = l.center + glm::vec3((i + 0.5f) / K - 0.5f, 0.0f, (j + 0.5f) / K - 0.5f) * l.size.x;
      if (segment_hits_sphere(P, q, c, r)) ++blocked;
    }
  return static_cast<double>(blocked) / (K * K);
}

// True where the exact m changes within `radius` pixels (the shadow edges of any part).
std::vector<bool> near_edge(const std::vector<int>& m, int size, int radius) {
  std::vector<bool> edge(m.size(), false);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      int v = m[y * size + x];
      for (int dy = -radius; dy <= radius && !edge[y * size + x]; ++dy)
        for (int dx = -radius; dx <= radius; ++dx) {
          int xx = std::clamp(x + dx, 0, size - 1), yy = std::clamp(y + dy, 0, size - 1);
          if (m[yy * size + xx] != v) {
            edge[y * size + x] = true;
            break;
          }
        }
    }
  return edge;
}

bool is_sphere_pixel(const Scene& s, int x, int y, int size) {
  const float h = s.camera.half_height;
  glm::vec3 P = plane_point(x, y, size, h);
  glm::vec2 d(P.x - s.objects[0].position.x, P.z - s.objects[0].position.z);
  // One pixel of margin around the silhouette of the (tessellated) sphere.
  return glm::length(d) < s.objects[0].radius + 2.0f * 2.0f * h / size;
}

TEST(Render, SampledMatchesExactPartVisibilityAwayFromEdges) {
  test::gl_context();
  const int size = 128, n = 16;
  Scene s = sphere_over_plane(size, 0.5f, 0.25f, 0.8f, n, "sampled");
  Renderer r(s);
  Frame f = r.render();
  std::vector<int> exact(size * size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) exact[y * size + x] = exact_visible_parts(s, plane_point(x, y, size), n);
  auto edge = near_edge(exact, size, 2);
  int compared = 0, wrong = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const int i = y * size + x;
      if (edge[i] || is_sphere_pixel(s, x, y, size)) continue;
      ASSERT_EQ(f.mask[i], 1);
      ++compared;
      // m on the GPU may be fractional only at a texel edge of a part's map; away from the
      // edges it must be the exact count.
      if (std::abs(f.visibility[i] * n - exact[i]) >= 0.5f) ++wrong;
    }
  EXPECT_GT(compared, size * size / 2);
  EXPECT_EQ(wrong, 0) << "of " << compared << " plane pixels away from shadow edges";
}

TEST(Render, Sampled256MatchesBlockedFractionOnThePlane) {
  test::gl_context();
  const int size = 96;
  Scene s = sphere_over_plane(size, 0.5f, 0.25f, 0.8f, 256, "sampled");
  s.render.shadow_map_size = 512;
  Renderer r(s);
  Frame f = r.render();
  double se = 0.0;
  int count = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      if (is_sphere_pixel(s, x, y, size)) continue;
      const int i = y * size + x;
      double e = f.shadow[i] - exact_blocked_fraction(s, plane_point(x, y, size));
      se += e * e;
      ++count;
    }
  const double rmse = std::sqrt(se / count);
  RecordProperty("rmse", std::to_string(rmse));
  EXPECT_LT(rmse, 0.02);
}

// Umbra under the sphere, lit far away, penumbra between; and the penumbra widens as the
// sphere rises (the gap between occluder and receiver grows).
int penumbra_width_on_row(const Frame& f, int row) {
  int w = 0;
  for (int x = 0; x < f.width; ++x) w += f.region(row * f.width + x) == 1;
  return w;
}

TEST(Render, FuzzyRegionsAndPenumbraGrowsWithDistance) {
  test::gl_context();
  const int size = 128;
  Scene low = sphere_over_plane(size, 0.35f, 0.25f, 0.8f, 64, "fuzzy", 1.5f);
  Scene high = sphere_over_plane(size, 0.9f, 0.25f, 0.8f, 64, "fuzzy", 1.5f);
  Frame fl = Renderer(low).render();
  Frame fh = Renderer(high).render();
  const int centre = size / 2;
  // The middle row passes under the sphere; the sphere itself hides the plane there, so take
  // a row just outside its silhouette for the penumbra width.
  const int row = centre + static_cast<int>(0.3f / (3.0f / size));
  EXPECT_GT(penumbra_width_on_row(fh, row), penumbra_width_on_row(fl, row) + 4);
  // Corners of the view see the whole light: lit.
  for (const Frame* f : {&fl, &fh}) {
    EXPECT_EQ(f->region(0), 0);
    EXPECT_EQ(f->region(size * size - 1), 0);
  }
  // Under a small light the sphere's umbra reaches past its silhouette: plane pixels that see
  // none of the parts are classified umbra, exactly where the exact count is 0.
  Scene small = sphere_over_plane(size, 0.35f, 0.25f, 0.1f, 16, "fuzzy");
  Frame fs = Renderer(small).render();
  int umbra = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      if (is_sphere_pixel(small, x, y, size)) continue;
      const int m = exact_visible_parts(small, plane_point(x, y, size), 16);
      const int reg = fs.region(y * size + x);
      if (m == 0 && reg == 2) ++umbra;
      if (m == 16) EXPECT_NE(reg, 2) << x << "," << y;
    }
  EXPECT_GT(umbra, 0);
  // Region agrees with the definition on every pixel (0 lit, 1 penumbra, 2 umbra).
  for (std::size_t i = 0; i < fl.shadow.size(); ++i) {
    if (!fl.mask[i]) continue;
    const int want = fl.shadow[i] == 0.0f ? 0 : fl.shadow[i] == 1.0f ? 2 : 1;
    ASSERT_EQ(fl.region(i), want);
  }
}

TEST(Render, FuzzyShadowIsTheFuzzySystemOfVisibilityAndDistance) {
  test::gl_context();
  const int size = 96;
  Scene s = sphere_over_plane(size, 0.5f, 0.25f, 0.8f, 16, "fuzzy");
  s.render.technique_options.set("fis", "paper");
  Frame f = Renderer(s).render();
  FuzzySystem fis = FuzzySystem::paper();
  double worst = 0.0;
  int exact_ends = 0;
  for (std::size_t i = 0; i < f.shadow.size(); ++i) {
    if (!f.mask[i]) continue;
    worst = std::max(worst, std::abs(f.shadow[i] - fis.evaluate(f.visibility[i], f.distance[i])));
    // The invariants hold exactly on the GPU too: m = n gives no shadow, m = 0 full shadow.
    if (f.visibility[i] == 1.0f) {
      ASSERT_EQ(f.shadow[i], 0.0f);
      ++exact_ends;
    }
    if (f.visibility[i] == 0.0f) {
      ASSERT_EQ(f.shadow[i], 1.0f);
      ++exact_ends;
    }
  }
  EXPECT_GT(exact_ends, 0);
  EXPECT_LT(worst, 1.0 / 256.0);
}

TEST(Render, DefaultFuzzyShadowIsItsSystemOfItsInputsWithExactEnds) {
  // technique = "fuzzy" without fis: smooth-16 for 16 parts, reading visibility and
  // smooth_visibility. fis_aov = "inputs" puts those two inputs into the visibility and
  // distance AOVs (what fss fis fit reads), so the shadow can be checked against the system.
  test::gl_context();
  Scene s = sphere_over_plane(96, 0.5f, 0.25f, 0.8f, 16, "fuzzy");
  // Seen from the side (45 degrees), so that the umbra under the sphere shows.
  s.camera.position = {0.0f, 3.5f, 3.5f};
  s.camera.up = {0.0f, 1.0f, 0.0f};
  s.render.technique_options.set("fis_aov", "inputs");
  const Frame f = Renderer(s).render();
  const FuzzySystem fis = FuzzySystem::shipped("smooth-16");
  ASSERT_EQ(fis.dimensions(), 2);
  double worst = 0.0;
  int lit = 0, umbra = 0, between = 0;
  for (std::size_t i = 0; i < f.shadow.size(); ++i) {
    if (!f.mask[i]) continue;
    const double x[2] = {f.visibility[i], f.distance[i]};
    worst = std::max(worst, std::abs(f.shadow[i] - fis.evaluate(x)));
    // Every tap of every part lit: exactly lit; none: exactly umbra.
    if (f.distance[i] == 1.0f) {
      ASSERT_EQ(f.shadow[i], 0.0f) << i;
      ++lit;
    } else if (f.distance[i] == 0.0f) {
      ASSERT_EQ(f.shadow[i], 1.0f) << i;
      ++umbra;
    } else {
      ++between;
    }
  }
  EXPECT_GT(lit, 0);
  EXPECT_GT(umbra, 0);
  EXPECT_GT(between, 100);
  EXPECT_LT(worst, 1.0 / 256.0);  // the 129² table against fuzzylite
}

TEST(Render, DepthBoundsPyramidChangesNoPixel) {
  // depth_bounds = "on" answers a part from the min-max pyramid where its whole footprint is
  // on one side; "off" takes every tap. The answers are the taps' own, so the frames match
  // (to float rounding of the same sums).
  test::gl_context();
  Scene s = sphere_over_plane(96, 0.5f, 0.25f, 0.8f, 16, "fuzzy");
  s.render.technique_options.set("depth_bounds", "on");
  const Frame on = Renderer(s).render();
  s.render.technique_options.set("depth_bounds", "off");
  const Frame off = Renderer(s).render();
  double worst = 0.0;
  for (std::size_t i = 0; i < on.shadow.size(); ++i)
    worst = std::max(worst, double(std::abs(on.shadow[i] - off.shadow[i])));
  EXPECT_LT(worst, 1e-5);
}

TEST(Render, DepthBoundsPyramidChangesNoPixelAtAnyMapSizeNorAVertex) {
  // The pyramid's levels differ from pixel to pixel and from vertex to vertex; they are
  // offsets into one texture level, so that no fetch depends on a per-invocation mip level
  // (llvmpipe once read some invocations' bounds from another invocation's level: umbra at lit
  // pixels of this side view and at lit vertices of the per-vertex cache). A map side that 8 does not
  // divide (300) has a partial last tile. The second frame reuses the maps: the objects read
  // the per-vertex cache filled with the pyramid's answers.
  test::gl_context();
  for (int map : {512, 300}) {
    SCOPED_TRACE(map);
    Scene s = sphere_over_plane(128, 0.5f, 0.25f, 0.8f, 16, "fuzzy", 2.0f);
    s.render.shadow_map_size = map;
    test::view_sphere_from_the_side(s);
    Frame on[2], off[2];
    s.render.technique_options.set("depth_bounds", "on");
    Renderer r_on(s);
    on[0] = r_on.render();
    on[1] = r_on.render();
    s.render.technique_options.set("depth_bounds", "off");
    Renderer r_off(s);
    off[0] = r_off.render();
    off[1] = r_off.render();
    ASSERT_EQ(r_on.stats().shadow_cache_fills, 1u);
    for (int f = 0; f < 2; ++f) {
      SCOPED_TRACE(f);
      double worst = 0.0;
      for (std::size_t i = 0; i < on[f].shadow.size(); ++i)
        worst = std::max(worst, double(std::abs(on[f].shadow[i] - off[f].shadow[i])));
      EXPECT_LT(worst, 1e-5);
    }
  }
}

TEST(Render, GeometryShaderPathEqualsLayeredPath) {
  test::gl_context();
  Scene s = sphere_over_plane(64, 0.5f, 0.25f, 0.8f, 16, "sampled");
  Frame a = Renderer(s).render();
  ::setenv("FSS_FORCE_GEOMETRY_SHADER", "1", 1);
  Renderer gs(s);
  Frame b = gs.render();
  ::unsetenv("FSS_FORCE_GEOMETRY_SHADER");
  EXPECT_EQ(gs.stats().layered_path, "geometry shader");
  for (std::size_t i = 0; i < a.shadow.size(); ++i) ASSERT_EQ(a.shadow[i], b.shadow[i]) << i;
}

TEST(Render, NoAcneOnLitSurfacesOfASphereOverAPlane) {
  test::gl_context();
  const int size = 128;
  Scene s = sphere_over_plane(size, 0.5f, 0.25f, 0.8f, 16, "sampled");
  // Look from the side and above, so the sphere's lit top and the plane are both in view.
  s.camera.projection = Camera::Projection::Perspective;
  s.camera.position = {1.6f, 1.4f, 1.6f};
  s.camera.target = {0.0f, 0.35f, 0.0f};
  s.camera.up = {0.0f, 1.0f, 0.0f};
  Renderer r(s);
  Frame f = r.render();
  glm::mat4 view, proj;
  camera_matrices(s.camera, size, size, view, proj);
  const glm::mat4 inv = glm::inverse(proj * view);
  const glm::vec3 c = s.objects[0].position;
  const float rad = s.objects[0].radius;
  auto parts = split_lights(s.lights, 16);
  int sphere_checked = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const int i = y * size + x;
      // Primary ray through the pixel centre.
      glm::vec2 ndc(2.0f * (x + 0.5f) / size - 1.0f, 1.0f - 2.0f * (y + 0.5f) / size);
      glm::vec4 a = inv * glm::vec4(ndc, -1.0f, 1.0f), b = inv * glm::vec4(ndc, 1.0f, 1.0f);
      glm::vec3 o = glm::vec3(a) / a.w, d = glm::normalize(glm::vec3(b) / b.w - o);
      glm::vec3 m = o - c;
      float B = glm::dot(m, d), C = glm::dot(m, m) - rad * rad, disc = B * B - C;
      if (disc > 0.0f) {
        glm::vec3 P = o + d * (-B - std::sqrt(disc));
        glm::vec3 N = glm::normalize(P - c);
        // Every part well above the tangent plane (by > 15 degrees): must be fully lit;
        // the convex sphere cannot shadow itself there and nothing else is above it.
        bool all_above = true;
        for (auto& p : parts) all_above &= glm::dot(N, glm::normalize(p.position - P)) > 0.26f;
        // Stay a pixel inside the silhouette, away from tessellation differences.
        if (all_above && disc > 0.02f * rad * rad) {
          ++sphere_checked;
          ASSERT_EQ(f.visibility[i], 1.0f) << "acne on the sphere at pixel " << x << "," << y;
        }
        continue;
      }
      // Plane pixels that see every part exactly: lit, no acne.
      if (d.y >= 0.0f) continue;
      glm::vec3 P = o + d * (-o.y / d.y);
      if (std::abs(P.x) > 1.9f || std::abs(P.z) > 1.9f) continue;
      int blocked = 0;
      for (auto& p : parts) blocked += segment_hits_sphere(P, p.position, c, rad * 1.05f);
      if (blocked == 0 && f.mask[i]) ASSERT_EQ(f.visibility[i], 1.0f) << "acne on the plane at " << x << "," << y;
    }
  EXPECT_GT(sphere_checked, 50);
}

TEST(Render, NoPeterPanningUnderABoxStandingOnThePlane) {
  // A box standing on the plane under a point light straight above: the plane right next to
  // the box's footprint (within 2 pixels) is in its shadow only where the box really covers
  // it; just outside its footprint the shadow must start without a lit gap.
  test::gl_context();
  const int size = 128;
  Scene s = sphere_over_plane(size, 0.5f, 0.25f, 0.8f, 1, "hard", 1.0f);
  s.objects[0].shape = Object::Shape::Box;
  s.objects[0].size = {0.5f, 0.5f, 0.5f};
  s.objects[0].position = {0.0f, 0.25f, 0.0f};
  s.lights[0].type = Light::Type::Point;
  s.lights[0].center = {0.6f, 2.0f, 0.0f};
  Frame f = Renderer(s).render();
  // Row through the middle: pixels just left of the box (x < -0.25) are in its shadow (the
  // light is to the right), exactly where the segment to the light hits the box.
  const int y = size / 2;
  int checked = 0;
  for (int x = 0; x < size; ++x) {
    glm::vec3 P = plane_point(x, y, size);
    if (P.x > -0.25f - 0.03f || P.x < -0.25f - 0.2f) continue;  // 0.03 m = 2 pixels
    // Shadow of the box top edge x=+0.25? The box spans [-0.25, 0.25]; the light at x=0.6,
    // height 2 projects the top-left edge (-0.25, 0.5) to x = -0.25 - 0.85 * 0.5 / 1.5.
    const float shadow_end = -0.25f - 0.85f * 0.5f / 1.5f;
    if (P.x < shadow_end + 0.03f) continue;
    ++checked;
    ASSERT_EQ(f.region(y * size + x), 2) << "lit gap (peter-panning) at x = " << P.x;
  }
  EXPECT_GT(checked, 5);
}

TEST(Render, CompositeEqualsThePhotoWhereNothingIsDrawnAndTheReceiverIsLit) {
  test::gl_context();
  test::TempDir dir("fss_render");
  const int size = 96;
  // A noisy photograph: every byte value appears, so the sRGB round trip is tested fully.
  cv::Mat photo(size, size, CV_8UC3);
  cv::randu(photo, cv::Scalar::all(0), cv::Scalar::all(256));
  const auto file = dir / "photo.png";
  ASSERT_TRUE(cv::imwrite(file.string(), photo));
  Scene s = sphere_over_plane(size, 0.5f, 0.25f, 0.8f, 16, "fuzzy");
  s.receiver.size = {1.2f, 1.2f};  // smaller than the view: some pixels see no receiver
  s.background.image = file;
  Frame f = Renderer(s).render();
  int untouched = 0, lit_receiver = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const int i = y * size + x;
      const bool nothing = !f.mask[i];
      const bool lit = f.mask[i] && f.shadow[i] == 0.0f && !is_sphere_pixel(s, x, y, size);
      if (!nothing && !lit) continue;
      (nothing ? untouched : lit_receiver)++;
      const cv::Vec3b bgr = photo.at<cv::Vec3b>(y, x);
      ASSERT_EQ(f.composite[3 * i + 0], bgr[2]) << x << "," << y;
      ASSERT_EQ(f.composite[3 * i + 1], bgr[1]) << x << "," << y;
      ASSERT_EQ(f.composite[3 * i + 2], bgr[0]) << x << "," << y;
    }
  EXPECT_GT(untouched, 100);
  EXPECT_GT(lit_receiver, 100);
}

TEST(Render, ShadowDarkensThePhotoByTheAmbientRule) {
  test::gl_context();
  const int size = 64;
  Scene s = sphere_over_plane(size, 0.6f, 0.25f, 0.05f, 16, "sampled");
  s.background.color = {1.0f, 1.0f, 1.0f};
  s.render.ambient = 0.25f;
  Frame f = Renderer(s).render();
  // A pixel in the umbra right under the sphere's rim, seen past it (the camera looks down,
  // so directly under the centre is hidden by the sphere): find any umbra plane pixel.
  int found = 0;
  for (int i = 0; i < size * size; ++i) {
    if (!f.mask[i] || f.region(i) != 2 || is_sphere_pixel(s, i % size, i / size, size)) continue;
    // White photo (linear 1) times ambient 0.25 -> sRGB 137 (0.25 encodes to 0.537).
    EXPECT_NEAR(f.composite[3 * i], 137, 1);
    ++found;
  }
  EXPECT_GT(found, 0);
}

}  // namespace
}  // namespace fss

namespace fss {
namespace {

// Multisampling changes only the pixels at silhouettes: the same render with 4 samples per
// pixel equals the 1-sample one (within one code value, the linear-space resolve) away from
// the sphere's outline, differs on it (anti-aliased), and keeps the untouched photo.
TEST(Render, MultisamplingAntialiasesEdgesOnly) {
  test::gl_context();
  const int size = 96;
  Scene s = test::sphere_over_plane(size, 0.5f, 0.3f, 0.05f, 4, "sampled");
  s.background.color = {0.9f, 0.9f, 0.9f};
  s.objects[0].color = {0.8f, 0.1f, 0.1f};
  Frame one = Renderer(s).render();
  s.render.msaa = 4;
  Frame four = Renderer(s).render();
  const float px = 2.0f / size;  // world units per pixel (half_height 1)
  int edge_changed = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const glm::vec3 P = test::plane_point(x, y, size);
      // Distance of the pixel centre from the sphere's outline and from its shadow's outline
      // (the small light makes the shadow nearly hard: its edge aliases too).
      const float from_sphere = std::abs(glm::length(glm::vec2(P.x, P.z)) - 0.3f);
      bool near_shadow_edge = false;
      for (int dy = -2; dy <= 2 && !near_shadow_edge; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const int xx = std::clamp(x + dx, 0, size - 1), yy = std::clamp(y + dy, 0, size - 1);
          if (one.region(yy * size + xx) != one.region(y * size + x)) near_shadow_edge = true;
        }
      int diff = 0;
      for (int c = 0; c < 3; ++c)
        diff = std::max(diff, std::abs(int(one.composite[3 * (y * size + x) + c]) -
                                       int(four.composite[3 * (y * size + x) + c])));
      if (from_sphere > 1.5f * px && !near_shadow_edge) {
        ASSERT_LE(diff, 1) << x << "," << y;
      } else if (from_sphere <= 0.5f * px && diff > 8) {
        ++edge_changed;
      }
    }
  EXPECT_GT(edge_changed, 20);  // the outline is about 2 pi r / px = 59 pixels long
}

// receiver.fade: inside the band along the rectangle's edge the shadow is the unfaded one
// times smoothstep(0, fade, distance to the edge), exactly 0 at the edge; farther in, unchanged.
TEST(ReceiverFade, ShadowFadesToZeroAtTheEdgeAndIsUntouchedInside) {
  test::gl_context();
  const int n = 96;
  Scene s = sphere_over_plane(n, 0.9f, 0.25f, 0.8f, 4, "sampled");
  s.render.shadow_cache = false;
  s.receiver.size = {1.2f, 1.2f};  // the penumbra (out to about 0.78) runs past the edge at +-0.6
  const Frame hard_edge = Renderer(s).render();
  s.receiver.fade = 0.2f;
  const Frame faded = Renderer(s).render();
  int inside = 0, band = 0;
  double max_err = 0.0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * n + x;
      const glm::vec3 p = plane_point(x, y, n);
      const float d = 0.6f - std::max(std::abs(p.x), std::abs(p.z));
      if (d <= 0.0f || hard_edge.mask[i] == 0 || glm::length(glm::vec2(p.x, p.z)) < 0.3f) continue;
      const float t = std::clamp(d / 0.2f, 0.0f, 1.0f);
      const double want = hard_edge.shadow[i] * t * t * (3.0f - 2.0f * t);
      max_err = std::max(max_err, std::abs(faded.shadow[i] - want));
      (d >= 0.2f ? inside : band) += hard_edge.shadow[i] > 0.05f;
      if (d >= 0.2f) EXPECT_EQ(faded.shadow[i], hard_edge.shadow[i]) << x << "," << y;
    }
  EXPECT_GT(inside, 100);
  EXPECT_GT(band, 300);
  EXPECT_LT(max_err, 1e-4);
}

}  // namespace
}  // namespace fss
