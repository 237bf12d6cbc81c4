// Shadow casters at the maps' resolution (src/shadowmaps/caster_lod.cpp) and shadow maps that
// are reused while nothing in light space changes: the LOD keeps closed meshes closed and stays
// within its bound, leaves small meshes whole, changes the rendered shadow by less than the
// maps can resolve, and the renderer counts its shadow passes.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <utility>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "bench/bench_models.h"
#include "fss/error.h"
#include "fss/lights.h"
#include "fss/mesh.h"
#include "fss/renderer.h"
#include "shadowmaps/caster_lod.h"
#include "shadowmaps/shadow_maps.h"
#include "shadowmaps/shadow_region.h"
#include "test_util.h"

namespace fss {
namespace {

// Uses of each undirected edge, and whether every directed edge appears once (consistent
// orientation).
struct EdgeCount {
  std::size_t boundary = 0, manifold = 0, over = 0;
  bool oriented = true;
};
EdgeCount count_edges(const Mesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> undirected, directed;
  for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = m.indices[t + k], b = m.indices[t + (k + 1) % 3];
      ++undirected[{std::min(a, b), std::max(a, b)}];
      if (++directed[{a, b}] > 1) {}
    }
  EdgeCount c;
  for (auto& [e, n] : undirected) (n == 1 ? c.boundary : n == 2 ? c.manifold : c.over)++;
  for (auto& [e, n] : directed) c.oriented &= n == 1;
  return c;
}

// A square grid of 2 x cells^2 triangles in the xz plane: an open mesh with a border.
Mesh grid(int cells) {
  Mesh m;
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i)
      m.positions.push_back({static_cast<float>(i) / cells, 0.0f, static_cast<float>(j) / cells});
  const auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (cells + 1) + i); };
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i)
      m.indices.insert(m.indices.end(), {at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j),
                                         at(i, j + 1), at(i + 1, j + 1)});
  compute_vertex_normals(m);
  return m;
}

// A closed unit sphere of 12 * 4^levels triangles: a cube, midpoint-subdivided and projected
// (make_sphere's seam does not weld exactly: cos and sin of 2 pi are not 1 and 0 in float).
Mesh cube_sphere(int levels) {
  Mesh m = weld_positions(make_box(glm::vec3(1.0f)));
  for (int k = 0; k < levels; ++k) m = subdivide_midpoint(m);
  for (auto& p : m.positions) p = glm::normalize(p);
  compute_vertex_normals(m);
  return m;
}

TEST(CasterLod, ReducesABigClosedMeshWithinItsBoundAndKeepsItClosed) {
  const Mesh sphere = cube_sphere(7);  // 196608 triangles
  ASSERT_EQ(count_edges(sphere).boundary, 0u);
  const float tolerance = 0.002f;
  const CasterLod lod = make_caster_lod(sphere, tolerance);
  ASSERT_TRUE(lod.reduced);
  EXPECT_EQ(lod.source_triangles, sphere.triangle_count());
  EXPECT_LT(lod.mesh.triangle_count(), sphere.triangle_count() / 8);
  EXPECT_LE(lod.error, tolerance);
  const EdgeCount e = count_edges(lod.mesh);
  EXPECT_EQ(e.boundary, 0u);
  EXPECT_EQ(e.over, 0u);
  EXPECT_TRUE(e.oriented);
  // The LOD keeps source vertices (on the sphere); its facets cut inside by their sagitta.
  // Points over each facet (a barycentric grid) measure the depth: within 2.5x the bound
  // (meshoptimizer's quadric error estimates the distance at the vertices, it does not bound
  // it; 1.87x measured here, docs/rendering.md). Facets that face inwards are folds, except
  // slivers (area under 1% of the longest edge squared, which cover no texel): at most 0.5%.
  float worst = 0.0f;
  int flipped = 0;
  for (std::size_t t = 0; t < lod.mesh.indices.size(); t += 3) {
    const glm::vec3 a = lod.mesh.positions[lod.mesh.indices[t]];
    const glm::vec3 b = lod.mesh.positions[lod.mesh.indices[t + 1]];
    const glm::vec3 c = lod.mesh.positions[lod.mesh.indices[t + 2]];
    EXPECT_NEAR(glm::length(a), 1.0f, 1e-5f);
    constexpr int K = 8;
    for (int i = 0; i <= K; ++i)
      for (int j = 0; i + j <= K; ++j) {
        const glm::vec3 p = a + (b - a) * (float(i) / K) + (c - a) * (float(j) / K);
        worst = std::max(worst, 1.0f - glm::length(p));
      }
    const glm::vec3 n = glm::cross(b - a, c - a);
    const float longest = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
    if (glm::length(n) > 0.02f * longest * longest && glm::dot(n, a + b + c) <= 0.0f) ++flipped;
  }
  EXPECT_LE(flipped, static_cast<int>(lod.mesh.triangle_count() / 200));
  EXPECT_LE(worst, 2.5f * tolerance);
  EXPECT_GT(worst, 0.1f * tolerance);  // it did use the room it had
}

TEST(MeshClosure, ClosedMeshesAreCulledOpenOnesAreNot) {
  EXPECT_EQ(mesh_closure(make_box(glm::vec3(1.0f, 2.0f, 0.5f))), Closure::Outward);
  // The built-in sphere's seam column is column 0 to the bit: it welds shut (it did not
  // while sin and cos of a float 2 pi put the seam a few 1e-8 away).
  for (int segments : {8, 64, 129}) EXPECT_EQ(mesh_closure(make_sphere(0.7f, segments)), Closure::Outward);
  Mesh inward = cube_sphere(2);
  EXPECT_EQ(mesh_closure(inward), Closure::Outward);
  for (std::size_t t = 0; t < inward.indices.size(); t += 3)
    std::swap(inward.indices[t + 1], inward.indices[t + 2]);
  EXPECT_EQ(mesh_closure(inward), Closure::Inward);
  EXPECT_EQ(mesh_closure(grid(4)), Closure::Open);
  EXPECT_EQ(mesh_closure(make_plane(1.0f, 1.0f)), Closure::Open);
  // One triangle removed opens it; one flipped makes its orientation inconsistent.
  Mesh holed = cube_sphere(1);
  holed.indices.resize(holed.indices.size() - 3);
  EXPECT_EQ(mesh_closure(holed), Closure::Open);
  Mesh flipped = cube_sphere(1);
  std::swap(flipped.indices[1], flipped.indices[2]);
  EXPECT_EQ(mesh_closure(flipped), Closure::Open);
  EXPECT_EQ(mesh_closure(Mesh{}), Closure::Open);
  // Two closed boxes sharing one edge (four faces there, paired): still closed.
  Mesh two = make_box(glm::vec3(1.0f));
  Mesh other = make_box(glm::vec3(1.0f));
  other.transform(glm::translate(glm::mat4(1.0f), glm::vec3(1.0f, 1.0f, 0.0f)));
  const auto base = static_cast<std::uint32_t>(two.positions.size());
  two.positions.insert(two.positions.end(), other.positions.begin(), other.positions.end());
  two.normals.insert(two.normals.end(), other.normals.begin(), other.normals.end());
  for (auto i : other.indices) two.indices.push_back(i + base);
  EXPECT_EQ(mesh_closure(two), Closure::Outward);
}

TEST(CasterLod, OpenMeshKeepsItsBorder) {
  Mesh g = grid(100);  // flat: every interior vertex can go
  const EdgeCount before = count_edges(g);
  const CasterLod lod = make_caster_lod(g, 1e-3f);
  ASSERT_TRUE(lod.reduced);
  EXPECT_LT(lod.mesh.triangle_count(), g.triangle_count() / 10);
  const EdgeCount after = count_edges(lod.mesh);
  EXPECT_GT(after.boundary, 0u);
  EXPECT_LE(after.boundary, before.boundary);
  EXPECT_EQ(after.over, 0u);
  // The border's corners stay where they were: the bounds are the source's.
  EXPECT_EQ(lod.mesh.min_corner(), g.min_corner());
  EXPECT_EQ(lod.mesh.max_corner(), g.max_corner());
}

TEST(CasterLod, SmallMeshesStayWhole) {
  // Under kMinLodTriangles: drawn as they are.
  const CasterLod box = make_caster_lod(make_box(glm::vec3(1.0f)), 0.1f);
  EXPECT_FALSE(box.reduced);
  EXPECT_TRUE(box.mesh.positions.empty());
  // Big enough, but coarse for the bound: no collapse fits under it, nothing is gained.
  const Mesh coarse = weld_positions(make_sphere(1.0f, 96));
  ASSERT_GE(coarse.triangle_count(), kMinLodTriangles);
  const CasterLod kept = make_caster_lod(coarse, 1e-6f);
  EXPECT_FALSE(kept.reduced);
  // Off.
  EXPECT_FALSE(make_caster_lod(weld_positions(make_sphere(1.0f, 256)), 0.0f).reduced);
}

TEST(CasterLod, CacheSharesOneLodPerMeshAndToleranceStep) {
  const Mesh sphere = weld_positions(make_sphere(1.0f, 200));
  const auto a = cached_caster_lod(sphere, 0.004f);
  const auto b = cached_caster_lod(sphere, 0.0041f);  // same step of 2^(1/4)
  const auto c = cached_caster_lod(sphere, 0.008f);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_NE(a.get(), c.get());
  // Rounded down: never looser than asked.
  EXPECT_LE(a->tolerance, 0.004f);
  EXPECT_GT(a->tolerance, 0.004f / std::exp2(0.25f));
  EXPECT_LT(c->mesh.triangle_count(), a->mesh.triangle_count());
}

TEST(CasterLod, ToleranceIsTheFinestTexelOverTheCasters) {
  LightPart sun;
  sun.directional = true;
  sun.direction = {0.0f, -1.0f, 0.0f};
  const PartGpu ortho = fit_part(sun, glm::vec3(0.0f), 1.0f, 1024);
  EXPECT_NEAR(caster_tolerance({ortho}, 0.5f), 0.5f * 2.0f * 1.02f / 1024.0f, 1e-7f);
  LightPart point;
  point.position = {0.0f, 4.0f, 0.0f};
  point.direction = {0.0f, -1.0f, 0.0f};
  const PartGpu near_part = fit_part(point, glm::vec3(0.0f), 1.0f, 1024);
  point.position = {0.0f, 8.0f, 0.0f};
  const PartGpu far_part = fit_part(point, glm::vec3(0.0f), 1.0f, 1024);
  // At the near plane (distance - radius) the cone's width is 2 (d - r) tan(asin(r / d)).
  const float r = 1.02f, d = 4.0f;
  const float texel = 2.0f * (d - r) * std::tan(std::asin(r / d)) / 1024.0f;
  EXPECT_NEAR(caster_tolerance({near_part, far_part}, 1.0f), texel, 1e-6f);
  EXPECT_EQ(caster_tolerance({near_part}, 0.0f), 0.0f);
}

// The share of `part`'s map that the projection of `points` covers, by projecting each through
// the part's view_proj (independent of how fit_part measures it).
float projected_coverage(const PartGpu& part, const std::vector<glm::vec3>& points) {
  glm::vec2 lo(1.0f), hi(0.0f);
  for (const glm::vec3& p : points) {
    const glm::vec4 clip = part.view_proj * glm::vec4(p, 1.0f);
    const glm::vec2 uv = glm::vec2(clip) / clip.w * 0.5f + 0.5f;
    lo = glm::min(lo, uv);
    hi = glm::max(hi, uv);
  }
  const glm::vec2 e = glm::clamp(hi, 0.0f, 1.0f) - glm::clamp(lo, 0.0f, 1.0f);
  return std::max(e.x, 0.0f) * std::max(e.y, 0.0f);
}

// The casters' vertices of an elongated box, seen from `part`: every one inside the map with at
// least the 4-texel margin, and texels finer than the bounding sphere's.
void expect_tight_fit(const LightPart& part) {
  Mesh box = make_box(glm::vec3(2.0f, 0.2f, 0.3f));
  box.transform(glm::translate(glm::mat4(1.0f), glm::vec3(0.3f, 0.2f, -0.1f)));
  CasterBounds b;
  b.center = 0.5f * (box.min_corner() + box.max_corner());
  b.radius = 0.5f * glm::length(box.max_corner() - box.min_corner());
  b.points = box.positions;
  constexpr int size = 512;
  const PartGpu sphere = fit_part(part, b.center, b.radius, size);
  float coverage = -1.0f;
  const PartGpu tight = fit_part(part, b, size, &coverage);
  EXPECT_LT(tight.params.z, 0.9f * sphere.params.z);
  EXPECT_GT(projected_coverage(tight, b.points), projected_coverage(sphere, b.points));
  EXPECT_NEAR(coverage, projected_coverage(tight, b.points), 1e-4f);
  const float margin = 4.0f / size - 1e-5f;
  for (const glm::vec3& p : b.points) {
    const glm::vec4 clip = tight.view_proj * glm::vec4(p, 1.0f);
    ASSERT_GT(clip.w, 0.0f);
    const glm::vec3 ndc = glm::vec3(clip) / clip.w;
    const glm::vec2 uv = glm::vec2(ndc) * 0.5f + 0.5f;
    EXPECT_GE(uv.x, margin);
    EXPECT_GE(uv.y, margin);
    EXPECT_LE(uv.x, 1.0f - margin);
    EXPECT_LE(uv.y, 1.0f - margin);
    EXPECT_GT(ndc.z, -1.0f);  // between the near and far planes
    EXPECT_LT(ndc.z, 1.0f);
  }
  // The near plane moves up to the nearest vertex (1% short of it, the ndc check above), never
  // beyond the sphere's; a box's corners lie well inside its sphere from a point part.
  EXPECT_GE(tight.params.x, sphere.params.x);
  if (!part.directional) EXPECT_GT(tight.params.x, 1.05f * sphere.params.x);
  EXPECT_EQ(tight.params.w, sphere.params.w);
}

TEST(PartFit, FrustaHoldEveryCasterTightly) {
  LightPart point;
  point.position = {-0.4f, 2.5f, 0.6f};
  point.direction = {0.0f, -1.0f, 0.0f};
  expect_tight_fit(point);
  LightPart sun;
  sun.directional = true;
  sun.direction = glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f));
  expect_tight_fit(sun);
  // A sphere's own projection is no smaller than its bounding cone: the cone stays.
  const Mesh ball = make_sphere(0.5f, 48);
  CasterBounds b{glm::vec3(0.0f), 0.5f, ball.positions};
  const PartGpu a = fit_part(point, b, 512), c = fit_part(point, b.center, b.radius, 512);
  EXPECT_NEAR(a.params.z, c.params.z, 0.02f * c.params.z);
}

// A 0.25 m sphere of ~130K triangles 0.5 m over the plane, as a mesh file, under a 0.8 m light.
Scene fine_sphere_scene(const test::TempDir& dir, float lod) {
  const auto file = dir / "fine_sphere.ply";
  if (!std::filesystem::exists(file)) write_ply(file, make_sphere(0.25f, 360), "test sphere");
  Scene s = test::sphere_over_plane(128, 0.5f, 0.25f, 0.8f, 16, "sampled");
  s.objects[0].shape = Object::Shape::Mesh;
  s.objects[0].mesh = file;
  s.render.shadow_lod = lod;
  return s;
}

TEST(ShadowLod, ShadowOfTheReducedCasterMatchesTheFullOne) {
  test::gl_context();
  test::TempDir dir("fss_lod");
  Renderer full(fine_sphere_scene(dir, 0.0f));
  Renderer reduced(fine_sphere_scene(dir, 0.5f));
  EXPECT_EQ(full.stats().caster_triangles, full.stats().caster_source_triangles);
  EXPECT_EQ(full.stats().lod_tolerance, 0.0f);
  EXPECT_GT(reduced.stats().lod_tolerance, 0.0f);
  EXPECT_LT(reduced.stats().caster_triangles * 4, reduced.stats().caster_source_triangles);
  const Frame a = full.render(), b = reduced.render();
  double sum = 0.0, worst = 0.0;
  int changed = 0;
  for (std::size_t i = 0; i < a.shadow.size(); ++i) {
    const double d = std::abs(a.shadow[i] - b.shadow[i]);
    sum += d;
    worst = std::max(worst, d);
    changed += d > 1e-6;
  }
  // Half a texel moves a part's shadow edge by at most about one bilinear tap.
  EXPECT_LT(sum / a.shadow.size(), 1e-3);
  EXPECT_LT(worst, 0.1);
  // Where every part is seen or none is, LOD or not, the ends are exact.
  for (std::size_t i = 0; i < a.shadow.size(); ++i)
    if (a.visibility[i] == 1.0f && b.visibility[i] != 1.0f) ASSERT_GT(a.shadow[i] + b.shadow[i], 0.0f);
  RecordProperty("changed_pixels", changed);
}

TEST(ShadowMapsReuse, CameraOnlyChangesKeepTheMapsLightChangesRedoThem) {
  test::gl_context();
  Scene s = test::sphere_over_plane(64, 0.5f, 0.25f, 0.8f, 4, "sampled");
  Renderer r(s);
  EXPECT_EQ(r.stats().shadow_passes, 0u);
  const Frame first = r.render();
  EXPECT_EQ(r.stats().shadow_passes, 1u);
  Camera c = s.camera;
  c.position.x += 0.3f;
  r.set_camera(c);
  r.render();
  r.set_camera(s.camera);
  const Frame again = r.render();
  EXPECT_EQ(r.stats().shadow_passes, 1u);
  // Reused maps: the objects' pixels exactly as before, the receiver's from its cache (the
  // ReceiverCache tests bound the difference). Lit stays lit where the pixel and its 8
  // neighbours were lit: beside a shadowed pixel the cache's bilinear lookup (texels finer
  // than a pixel) may blend a step of sampled:4's hard edges that lies inside the pixel, an
  // anti-aliased edge (up to 0.033 here, depending on where the texels fall).
  for (int y = 1; y + 1 < first.height; ++y)
    for (int x = 1; x + 1 < first.width; ++x) {
      bool lit = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::size_t j = static_cast<std::size_t>(y + dy) * first.width + x + dx;
          lit = lit && first.mask[j] && first.shadow[j] == 0.0f;
        }
      if (lit) ASSERT_LE(again.shadow[static_cast<std::size_t>(y) * first.width + x], 0.02f) << x << "," << y;
    }
  EXPECT_EQ(r.stats().shadow_cache_fills, 1u);
  r.invalidate_shadows();
  r.render();
  EXPECT_EQ(r.stats().shadow_passes, 2u);

  // A moved light: refitted maps, rendered again, the shadow moves with it.
  std::vector<Light> lights = s.lights;
  lights[0].center.x += 0.4f;
  r.set_lights(lights);
  const Frame moved = r.render();
  EXPECT_EQ(r.stats().shadow_passes, 3u);
  EXPECT_EQ(r.stats().parts, 4);
  EXPECT_NE(moved.shadow, first.shadow);
  // The same as a renderer made for those lights from the start.
  Scene s2 = s;
  s2.lights = lights;
  Renderer fresh(s2);
  EXPECT_EQ(fresh.render().shadow, moved.shadow);

  // Another part count rebuilds the technique: 16 maps from now on.
  lights[0].parts = 16;
  r.set_lights(lights);
  r.render();
  EXPECT_EQ(r.stats().parts, 16);
  EXPECT_EQ(r.stats().shadow_passes, 4u);
  // Lights that give no parts are refused and the old ones stay.
  EXPECT_THROW(r.set_lights({}), InputError);
  EXPECT_EQ(r.stats().parts, 16);
  r.render();
  EXPECT_EQ(r.stats().shadow_passes, 4u);
}

// The receiver skips the technique where no shadow can fall: every output is the same as with
// the technique run everywhere, for every technique (their filters reach differently far).
TEST(ShadowMapsReuse, AnObjectMovedRedoesTheMapsAndItsShadowFollows) {
  test::gl_context();
  Scene s = test::sphere_over_plane(64, 0.5f, 0.25f, 0.8f, 4, "sampled");
  s.render.shadow_cache = false;  // every frame computed the same way
  Renderer r(s);
  const Frame first = r.render();
  Camera c = s.camera;
  c.position.x += 0.2f;
  r.set_camera(c);
  r.render();
  r.set_camera(s.camera);
  EXPECT_EQ(r.stats().shadow_passes, 1u);
  // Moved 0.3 m along x and lifted 0.1 m: the maps are redone and the picture is the one a
  // renderer made with the object there from the start (uploaded as it was and moved on the GPU
  // there, moved on the CPU here: the same to rounding).
  const glm::mat4 motion = glm::translate(glm::mat4(1.0f), glm::vec3(0.3f, 0.1f, 0.0f));
  r.set_object_transform(0, motion);
  const Frame moved = r.render();
  EXPECT_EQ(r.stats().shadow_passes, 2u);
  Scene s2 = s;
  s2.objects[0].position += glm::vec3(0.3f, 0.1f, 0.0f);
  const Frame fresh = Renderer(s2).render();
  double se = 0.0, moved_by = 0.0;
  int mask_differs = 0;
  for (std::size_t i = 0; i < fresh.shadow.size(); ++i) {
    se += (moved.shadow[i] - fresh.shadow[i]) * (moved.shadow[i] - fresh.shadow[i]);
    moved_by += std::abs(moved.shadow[i] - first.shadow[i]);
    mask_differs += moved.mask[i] != fresh.mask[i];
  }
  EXPECT_LT(std::sqrt(se / fresh.shadow.size()), 0.01);
  EXPECT_LE(mask_differs, 2);
  EXPECT_GT(moved_by / fresh.shadow.size(), 0.01);  // the shadow did move
  // Back where the file puts it: the first picture again, exactly.
  r.set_object_transform(0, glm::mat4(1.0f));
  EXPECT_EQ(r.render().shadow, first.shadow);
  EXPECT_EQ(r.stats().shadow_passes, 3u);
  // Bad motions are refused and change nothing.
  EXPECT_THROW(r.set_object_transform(1, motion), InputError);
  EXPECT_THROW(r.set_object_transform(0, glm::mat4(0.0f)), InputError);
  glm::mat4 nan(1.0f);
  nan[3][0] = std::nanf("");
  EXPECT_THROW(r.set_object_transform(0, nan), InputError);
  EXPECT_EQ(r.render().shadow, first.shadow);
  EXPECT_EQ(r.stats().shadow_passes, 3u);
}

// Receiver pixels whose 7x7 neighbourhood holds only `value` in `f`.
std::vector<bool> flat_neighbourhood(const Frame& f, float value) {
  std::vector<bool> out(f.shadow.size(), false);
  for (int y = 3; y < f.height - 3; ++y)
    for (int x = 3; x < f.width - 3; ++x) {
      bool flat = true;
      for (int dy = -3; dy <= 3 && flat; ++dy)
        for (int dx = -3; dx <= 3 && flat; ++dx) {
          const std::size_t j = static_cast<std::size_t>(y + dy) * f.width + x + dx;
          flat = f.mask[j] && f.shadow[j] == value;
        }
      out[static_cast<std::size_t>(y) * f.width + x] = flat;
    }
  return out;
}

// Pixels of `cached` whose 3x3 neighbourhood lies wholly on the objects (`objects`: as `mask`)
// or wholly on the receiver in `direct`, and whose value lies more than `slack` outside the
// range `direct` takes there; each is reported.
int outside_neighbourhood_range(const Frame& direct, const Frame& cached,
                                const std::vector<std::uint8_t>& mask, bool objects,
                                float slack = 0.02f) {
  int outside = 0;
  for (int y = 1; y + 1 < direct.height; ++y)
    for (int x = 1; x + 1 < direct.width; ++x) {
      float lo = 1.0f, hi = 0.0f;
      bool all = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::size_t j = static_cast<std::size_t>(y + dy) * direct.width + x + dx;
          all = all && direct.mask[j] && (mask[j] != 0) == objects;
          lo = std::min(lo, direct.shadow[j]);
          hi = std::max(hi, direct.shadow[j]);
        }
      const float c = cached.shadow[static_cast<std::size_t>(y) * direct.width + x];
      if (all && (c < lo - slack || c > hi + slack)) {
        ++outside;
        ADD_FAILURE() << (objects ? "object" : "receiver") << " pixel " << x << "," << y << ": "
                      << c << " not in [" << lo << ", " << hi << "]";
      }
    }
  return outside;
}

TEST(ReceiverCache, AReusedFrameReadsTheReceiversShadowFromTheCacheAndChangesItLittle) {
  test::gl_context();
  for (const char* technique : {"hard", "sampled", "pcss", "fuzzy"}) {
    SCOPED_TRACE(technique);
    Scene s = test::sphere_over_plane(128, 0.5f, 0.25f, 0.8f, 16, technique, 2.0f);
    s.render.shadow_map_size = 512;
    Renderer r(s);
    const Frame direct = r.render();  // maps just rendered: the technique on every pixel
    EXPECT_EQ(r.stats().shadow_cache_fills, 0u);
    const Frame cached = r.render();  // maps reused: the receiver reads the cache
    EXPECT_EQ(r.stats().shadow_cache_fills, 1u);
    EXPECT_EQ(r.stats().shadow_passes, 1u);
    EXPECT_GT(r.stats().receiver_cache_w, 0);
    r.render();
    EXPECT_EQ(r.stats().shadow_cache_fills, 1u);  // filled once while the maps stay
    double se = 0.0, max_err = 0.0;
    int n = 0, differ = 0;
    for (std::size_t i = 0; i < direct.shadow.size(); ++i) {
      if (!direct.mask[i]) continue;
      const double e = std::abs(cached.shadow[i] - direct.shadow[i]);
      se += e * e;
      max_err = std::max(max_err, e);
      differ += e > 0.0;
      ++n;
    }
    const double rmse = std::sqrt(se / n);
    EXPECT_LT(rmse, 0.01);
    EXPECT_GT(differ, 0);  // it did read the cache
    // The cache's texels (about 6 mm) are far smaller than a pixel here (31 mm): a receiver
    // pixel reads a value between those the technique gives on the receiver within a pixel of
    // it, give or take 0.02 (a bilinear blend across a hard edge is an anti-aliased edge, not an
    // error). The objects' pixels: those a render without the receiver covers.
    Scene no_receiver = s;
    no_receiver.receiver.enabled = false;
    const std::vector<std::uint8_t> object = Renderer(no_receiver).render().mask;
    // The objects' pixels: hard's triangles lit or in umbra at all three vertices skip the
    // technique and the others run it as before; the dearer techniques interpolate their
    // surface lattices (samples at most 0.75 pixels apart, shading/surface_cache.h), so an
    // object pixel reads a value between those the technique gives within a pixel of it,
    // give or take 0.02, as the receiver's do. This sphere is about 40 pixels wide and its
    // shadow changes fast from pixel to pixel: the RMSE against the centres' values was
    // 0.0104 (sampled), 0.0162 (pcss) and 0.0118 (fuzzy); against the reference the lattices
    // lower the mesh suite's object errors (docs/rendering.md).
    double object_se = 0.0;
    int object_n = 0, object_differ = 0;
    for (std::size_t i = 0; i < object.size(); ++i) {
      if (!object[i] || !direct.mask[i]) continue;
      const double e = cached.shadow[i] - direct.shadow[i];
      object_se += e * e;
      object_differ += e != 0.0;
      ++object_n;
    }
    ASSERT_GT(object_n, 100);
    EXPECT_LT(std::sqrt(object_se / object_n), 0.02);
    // Objects' pixels and receiver's: each within 0.02 of its direct 3x3 neighbourhood.
    EXPECT_EQ(outside_neighbourhood_range(direct, cached, object, true), 0);
    EXPECT_EQ(outside_neighbourhood_range(direct, cached, object, false), 0);
    // Lit stays exactly lit and umbra exactly umbra away from the penumbra.
    const std::vector<bool> lit = flat_neighbourhood(direct, 0.0f);
    const std::vector<bool> umbra = flat_neighbourhood(direct, 1.0f);
    for (std::size_t i = 0; i < lit.size(); ++i) {
      if (lit[i]) ASSERT_EQ(cached.shadow[i], 0.0f) << i;
      if (umbra[i]) ASSERT_EQ(cached.shadow[i], 1.0f) << i;
    }

    // Off: every frame runs the technique, reused maps give exactly the first picture.
    s.render.shadow_cache = false;
    Renderer off(s);
    const Frame a = off.render(), b = off.render();
    EXPECT_EQ(a.shadow, b.shadow);
    EXPECT_EQ(a.shadow, direct.shadow);
    EXPECT_EQ(off.stats().shadow_cache_fills, 0u);
  }
}

// For a technique dearer than a few lookups a point the receiver's texture is sized by what
// the camera can tell apart (texels no finer than 0.75 pixels at its nearest point) and sized
// and filled again when the camera comes much closer; a cheap one keeps the maps' resolution
// whatever the camera does.
TEST(ReceiverCache, ADearTechniquesTextureFollowsTheCamera) {
  test::gl_context();
  for (const char* technique : {"hard", "fuzzy"}) {
    SCOPED_TRACE(technique);
    Scene s = test::sphere_over_plane(96, 0.5f, 0.25f, 0.8f, 16, technique, 2.0f);
    s.render.shadow_map_size = 512;
    test::view_sphere_from_the_side(s);
    const Camera near = s.camera;
    s.camera.position = s.camera.target + 4.0f * (s.camera.position - s.camera.target);
    Renderer r(s);
    r.render();
    r.render();  // maps reused: the texture filled
    ASSERT_EQ(r.stats().shadow_cache_fills, 1u);
    const int far_w = r.stats().receiver_cache_w;
    ASSERT_GT(far_w, 0);
    Camera c = s.camera;
    c.position.x += 0.002f;  // a small move keeps it
    r.set_camera(c);
    r.render();
    EXPECT_EQ(r.stats().shadow_cache_fills, 1u);
    r.set_camera(near);  // four times closer
    r.render();
    if (std::string(technique) == "hard") {
      EXPECT_EQ(r.stats().shadow_cache_fills, 1u);
      EXPECT_EQ(r.stats().receiver_cache_w, far_w);
    } else {
      // Filled again (with the objects' lattices), with finer texels.
      std::printf("receiver texture %d texels wide far, %d near\n", far_w, r.stats().receiver_cache_w);
      EXPECT_EQ(r.stats().shadow_cache_fills, 2u);
      EXPECT_GT(r.stats().receiver_cache_w, far_w);
    }
  }
}

// The test sphere seen from the side with 512² maps, without its receiver: the objects'
// pixels alone.
Scene sphere_seen_alone(int size, int parts, const char* technique) {
  Scene s = test::sphere_over_plane(size, 0.5f, 0.25f, 0.8f, parts, technique, 2.0f);
  s.render.shadow_map_size = 512;
  test::view_sphere_from_the_side(s);
  s.receiver.enabled = false;
  return s;
}

// For techniques of a few lookups a point (sampled with four parts, sampled:2) the vertices
// alone are kept: a triangle lit or in umbra at all three skips the technique.
TEST(ShadowCache, AnObjectsTrianglesLitOrInUmbraAtEveryVertexSkipTheTechnique) {
  test::gl_context();
  for (const auto& [technique, parts] : {std::pair{"sampled", 2}, std::pair{"sampled", 4}}) {
    SCOPED_TRACE(technique);
    Scene s = sphere_seen_alone(128, parts, technique);
    Renderer r(s);
    const Frame direct = r.render();
    const Frame cached = r.render();
    EXPECT_EQ(r.stats().shadow_cache_fills, 1u);
    int n = 0, lit = 0, umbra = 0, penumbra = 0, differ = 0;
    double se = 0.0;
    const std::vector<bool> flat_lit = flat_neighbourhood(direct, 0.0f);
    const std::vector<bool> flat_umbra = flat_neighbourhood(direct, 1.0f);
    for (std::size_t i = 0; i < direct.shadow.size(); ++i) {
      if (!direct.mask[i]) continue;
      ++n;
      const double e = cached.shadow[i] - direct.shadow[i];
      se += e * e;
      differ += e != 0.0;
      const int region = direct.region(i);
      lit += region == 0;
      penumbra += region == 1;
      umbra += region == 2;
      // Where the direct frame is flat lit or flat umbra the shortcut gives the same.
      if (flat_lit[i]) ASSERT_EQ(cached.shadow[i], 0.0f) << i;
      if (flat_umbra[i]) ASSERT_EQ(cached.shadow[i], 1.0f) << i;
      // The visibility AOV is exact at both ends as well.
      if (flat_lit[i]) ASSERT_EQ(cached.visibility[i], 1.0f) << i;
      if (flat_umbra[i]) ASSERT_EQ(cached.visibility[i], 0.0f) << i;
    }
    // Every region is in view: lit triangles for the shortcut, umbra and penumbra beside them
    // (four parts' steps leave fewer penumbra pixels than sixteen's: 30 here).
    EXPECT_GT(lit, n / 10);
    EXPECT_GT(umbra, n / 10);
    EXPECT_GT(penumbra, 20);
    // A triangle lit (or in umbra) at its three vertices but crossed by a shadow (or a gap)
    // thinner than itself is the shortcuts' one error; on this sphere (about 7 mm triangles)
    // there is none to speak of.
    EXPECT_LT(std::sqrt(se / n), 0.01);
    // The colour: for a technique of one lookup a part (FSS_VERTEX_DIRECT) the unshadowed
    // direct light is interpolated from the vertices (vertex_cache.vert) instead of summed
    // per pixel. Where the shadow is the same, the colour is within 3 of 255 per channel
    // (8-bit sRGB) of the per-pixel sum (measured: 3 for sampled's two parts, 1 for four):
    // the sum is smooth at this sphere's triangle size.
    int compared = 0, worst = 0;
    for (std::size_t i = 0; i < direct.shadow.size(); ++i) {
      if (!direct.mask[i] || cached.shadow[i] != direct.shadow[i]) continue;
      ++compared;
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(int(cached.composite[3 * i + c]) - int(direct.composite[3 * i + c])));
    }
    std::printf("%s:%d: colour within %d of the per-pixel sum\n", technique, parts, worst);
    EXPECT_GT(compared, n / 2);
    EXPECT_LE(worst, 3);
    // ...and it does come from the vertices: a shader that read no vertex cache would match
    // the per-pixel sum exactly.
    EXPECT_GT(worst, 0);
  }
}

// `hard` keeps no vertex cache (Renderer's vertex_cache_pays): its one lookup costs less than
// the cache's loads. Its reused frame is its direct frame, to the bit.
TEST(ShadowCache, HardKeepsNoVertexCache) {
  test::gl_context();
  Scene s = sphere_seen_alone(128, 16, "hard");
  Renderer r(s);
  const Frame direct = r.render();
  const Frame reused = r.render();
  EXPECT_EQ(r.stats().shadow_passes, 1u);  // the map was reused
  EXPECT_EQ(r.stats().shadow_cache_fills, 0u);
  EXPECT_EQ(reused.shadow, direct.shadow);
  EXPECT_EQ(reused.composite, direct.composite);
}

// The objects' shadow kept on their surfaces (shading/surface_cache.h): while the maps are
// reused, techniques dearer than a few lookups a point fill a lattice of samples on every
// triangle once, and the object pass interpolates it. An interpolated answer is the
// technique's at points up to 0.75 pixels apart, so it may differ from the pixel centre's by
// what the shadow changes over that much: the test holds it to what sampling every pixel 0.4
// pixels off its centre gives, while the camera moves one to six pixels a frame; a camera
// that comes much closer lays the lattices out again.
TEST(ShadowCache, AMovingCameraReadsTheObjectsShadowFromTheirSurfaces) {
  test::gl_context();
  const int size = 192;
  for (const char* technique : {"sampled", "fuzzy"}) {
    SCOPED_TRACE(technique);
    Scene s = sphere_seen_alone(size, 16, technique);
    Scene off = s;
    off.render.shadow_cache = false;
    Renderer r(s), direct(off), jittered(off);
    r.render();  // maps rendered: nothing kept
    EXPECT_EQ(r.stats().shadow_cache_fills, 0u);
    r.render();  // maps reused: the lattices filled
    EXPECT_EQ(r.stats().shadow_cache_fills, 1u);
    const std::uint64_t samples = r.stats().surface_cache_samples;
    // The sphere is about 130 pixels wide: at 0.75 pixels a sample, some 10^4 samples or more.
    EXPECT_GT(samples, 10000u);
    // Drawn apart from the rest (SurfaceCache::Draw): some triangles have a lattice, the lit
    // side's do not.
    EXPECT_GT(r.stats().surface_cache_triangles, 0u);
    EXPECT_LT(r.stats().surface_cache_triangles, r.stats().scene_triangles);
    double se = 0.0, jitter_se = 0.0;
    int n = 0;
    for (int k = 1; k <= 6; ++k) {
      // An AR view: one to six pixels' move a frame, turning about the sphere.
      Camera c = s.camera;
      c.position += glm::vec3(0.004f * k, 0.002f * k, -0.004f * k);
      r.set_camera(c);
      direct.set_camera(c);
      // The same view 0.3 pixels right and up (at the sphere's distance).
      const glm::vec3 forward = glm::normalize(c.target - c.position);
      const glm::vec3 right = glm::normalize(glm::cross(forward, c.up));
      const glm::vec3 up = glm::cross(right, forward);
      const float pixel = 2.0f * glm::length(c.target - c.position) *
                          std::tan(glm::radians(0.5f * c.fov_y)) / static_cast<float>(size);
      Camera cj = c;
      cj.position += 0.3f * pixel * (right + up);
      cj.target += 0.3f * pixel * (right + up);
      jittered.set_camera(cj);
      const Frame kept = r.render(), truth = direct.render(), off_centre = jittered.render();
      const std::vector<bool> flat_lit = flat_neighbourhood(truth, 0.0f);
      const std::vector<bool> flat_umbra = flat_neighbourhood(truth, 1.0f);
      for (int y = 1; y + 1 < size; ++y)
        for (int x = 1; x + 1 < size; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * size + x;
          bool inside = true;  // silhouettes move with the jitter: compare the objects' inside
          for (int d = 0; d < 9; ++d) {
            const std::size_t j = i + (d / 3 - 1) * size + (d % 3 - 1);
            inside = inside && truth.mask[j] && off_centre.mask[j] && kept.mask[j];
          }
          if (!inside) continue;
          const double e = kept.shadow[i] - truth.shadow[i];
          const double ej = off_centre.shadow[i] - truth.shadow[i];
          se += e * e;
          jitter_se += ej * ej;
          ++n;
          // Away from any penumbra lit stays lit and umbra umbra, to the 0.02 (a map
          // texel is smaller than a pixel here: a sample off the centre may catch a speck of
          // the terminator's self-shadow that the centres miss).
          if (flat_lit[i]) ASSERT_LE(kept.shadow[i], 0.02f) << x << "," << y;
          if (flat_umbra[i]) ASSERT_GE(kept.shadow[i], 0.98f) << x << "," << y;
        }
    }
    // The camera moved about a tenth of the sphere's distance: the same lattices all along.
    EXPECT_EQ(r.stats().shadow_cache_fills, 1u);
    const double rmse = std::sqrt(se / n), jitter_rmse = std::sqrt(jitter_se / n);
    std::printf("%s: %llu samples, shadow RMSE %.4f against the centres, %.4f off them\n",
                technique, static_cast<unsigned long long>(samples), rmse, jitter_rmse);
    // Measured (2026-12-24): sampled 0.0061 against 0.0142 off the centres; the fuzzy
    // default's taps turn from sample to sample (per-point noise), which the off-centre frame,
    // keyed to the same pixels, does not: 0.0103 against 0.0136.
    if (std::string(technique) == "sampled")
      EXPECT_LT(rmse, 1.25 * jitter_rmse + 0.001);
    else
      EXPECT_LT(rmse, 2.0 * jitter_rmse + 0.001);
    // A third of the way to the sphere: the lattices are laid out again, finer (about
    // 1.5^2 times the samples).
    Camera near = s.camera;
    near.position += (near.target - near.position) / 3.0f;
    r.set_camera(near);
    r.render();
    EXPECT_EQ(r.stats().shadow_cache_fills, 2u);
    EXPECT_GT(r.stats().surface_cache_samples, 3 * samples / 2);
    // After the lights change the maps are drawn again and then the lattices filled again.
    r.set_lights(s.lights);
    r.render();
    EXPECT_EQ(r.stats().shadow_cache_fills, 2u);
    r.render();
    EXPECT_EQ(r.stats().shadow_cache_fills, 3u);
  }
  // A technique no dearer than reading the lattice (hard: one lookup) keeps none.
  Scene s = test::sphere_over_plane(64, 0.5f, 0.25f, 0.8f, 16, "hard", 2.0f);
  Renderer hard(s);
  hard.render();
  hard.render();
  EXPECT_EQ(hard.stats().surface_cache_samples, 0u);
}

// A moved and mirrored object (its winding turned round, GL's facing reversed) keeps the right
// side's lattice: the reused frame reads what running the technique on every pixel gives,
// within what the lattice's spacing allows.
TEST(ShadowCache, AMirroredObjectsLatticeMatchesTheDirectFrame) {
  test::gl_context();
  Scene s = sphere_seen_alone(128, 16, "fuzzy");
  Scene off = s;
  off.render.shadow_cache = false;
  // Mirrored in x about the sphere's centre, moved 5 cm along it and turned a little.
  const glm::vec3 centre(0.0f, 0.5f, 0.0f);
  const glm::mat4 motion = glm::translate(glm::mat4(1.0f), centre + glm::vec3(0.05f, 0.0f, 0.0f)) *
                           glm::rotate(glm::mat4(1.0f), 0.4f, glm::vec3(0.0f, 1.0f, 0.0f)) *
                           glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f)) *
                           glm::translate(glm::mat4(1.0f), -centre);
  Renderer r(s), direct(off);
  r.set_object_transform(0, motion);
  direct.set_object_transform(0, motion);
  r.render();
  const Frame cached = r.render();  // maps reused: the lattices
  EXPECT_EQ(r.stats().shadow_cache_fills, 1u);
  EXPECT_GT(r.stats().surface_cache_samples, 1000u);
  const Frame truth = direct.render();
  double se = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < truth.shadow.size(); ++i) {
    if (!truth.mask[i] || !cached.mask[i]) continue;
    const double e = cached.shadow[i] - truth.shadow[i];
    se += e * e;
    ++n;
  }
  ASSERT_GT(n, 1000);
  // The wrong side's lattice, or none, would be off by the whole shadow (about 0.4).
  const double rmse = std::sqrt(se / n);
  std::printf("mirrored sphere: shadow RMSE %.4f against the direct frame\n", rmse);
  EXPECT_LT(rmse, 0.02);
  // Within 0.05 of each pixel's direct neighbourhood: the fuzzy default's rotated taps give
  // every point its own noise of a few hundredths, and the lattice interpolates other points'
  // (with 0.02, 3 pixels lay 0.024-0.025 outside; the RMSE was 0.0107).
  EXPECT_EQ(outside_neighbourhood_range(truth, cached, truth.mask, true, 0.05f), 0);
}

// A receiver without its texture cache (a depth receiver; here the plane with the shadow
// region off, which turns the texture off too) takes earlier frames' answers the same way.
TEST(ShadowCache, AReceiverWithoutItsTextureReusesEarlierFramesShadow) {
  test::gl_context();
  ::setenv("FSS_NO_REGION_CULL", "1", 1);
  for (const char* technique : {"sampled", "fuzzy"}) {
    SCOPED_TRACE(technique);
    Scene s = test::sphere_over_plane(128, 0.5f, 0.25f, 0.8f, 16, technique, 2.0f);
    s.render.shadow_map_size = 512;
    Scene off = s;
    off.render.shadow_cache = false;
    Scene objects_only = off;  // its mask tells the objects' pixels from the receiver's
    objects_only.receiver.enabled = false;
    Renderer r(s), direct(off), objects(objects_only);
    r.render();
    r.render();  // the first records
    EXPECT_EQ(r.stats().receiver_cache_w, 0);  // no texture: the records serve the receiver
    std::uint64_t reused = 0, computed = 0;
    double se = 0.0;
    int n = 0;
    for (int k = 1; k <= 4; ++k) {
      Camera c = s.camera;
      c.position += glm::vec3(0.01f * k, 0.0f, 0.007f * k);
      c.target += glm::vec3(0.01f * k, 0.0f, 0.007f * k);
      r.set_camera(c);
      direct.set_camera(c);
      objects.set_camera(c);
      const Frame kept = r.render(), truth = direct.render(), object = objects.render();
      reused += r.stats().history_reused;
      computed += r.stats().history_computed;
      const std::vector<bool> flat_lit = flat_neighbourhood(truth, 0.0f);
      const std::vector<bool> flat_umbra = flat_neighbourhood(truth, 1.0f);
      for (std::size_t i = 0; i < truth.shadow.size(); ++i) {
        if (!truth.mask[i] || object.mask[i]) continue;  // the receiver's pixels
        const double e = kept.shadow[i] - truth.shadow[i];
        se += e * e;
        ++n;
        if (flat_lit[i]) ASSERT_LE(kept.shadow[i], 0.02f) << i;
        if (flat_umbra[i]) ASSERT_GE(kept.shadow[i], 0.98f) << i;
      }
    }
    ASSERT_GT(n, 1000);
    EXPECT_GT(reused, 4 * computed);
    EXPECT_LT(std::sqrt(se / n), 0.01);
  }
  ::unsetenv("FSS_NO_REGION_CULL");
}

TEST(ShadowRegion, SkippingTheLitReceiverChangesNoPixel) {
  test::gl_context();
  for (const char* technique : {"hard", "sampled", "pcf", "pcss", "fuzzy"}) {
    SCOPED_TRACE(technique);
    Scene s = test::sphere_over_plane(96, 0.5f, 0.25f, 0.8f, 16, technique, 2.0f);
    s.render.shadow_map_size = 256;
    ::setenv("FSS_NO_REGION_CULL", "1", 1);
    const Frame full = Renderer(s).render();
    ::unsetenv("FSS_NO_REGION_CULL");
    Renderer culling(s);
    const Frame culled = culling.render();
    // The region is smaller than the 4 m plane in view: there was something to skip.
    EXPECT_GT(culling.stats().shadow_region_w, 0.0f);
    EXPECT_LT(culling.stats().shadow_region_w, 3.0f);
    EXPECT_EQ(full.shadow, culled.shadow);
    EXPECT_EQ(full.visibility, culled.visibility);
    EXPECT_EQ(full.distance, culled.distance);
    EXPECT_EQ(full.composite, culled.composite);
    // The receiver's mask and depth order too: beyond the region's window rectangle the
    // receiver is drawn without the technique (renderer.cpp, draw_lit_receiver).
    EXPECT_EQ(full.mask, culled.mask);
    EXPECT_EQ(full.transmittance, culled.transmittance);
    // The view (4 m of a 4 m plane) holds lit receiver beyond the region: it did skip some.
    int lit = 0;
    for (std::size_t i = 0; i < full.shadow.size(); ++i) lit += full.mask[i] && full.shadow[i] == 0.0f;
    EXPECT_GT(lit, static_cast<int>(full.shadow.size() / 4));
  }
}

// The casters of the shadow-region tests: a 0.4 m box whose centre is 0.5 m over the plane.
CasterBounds box_over_plane() {
  const Mesh box = make_box(glm::vec3(0.4f));
  CasterBounds b{glm::vec3(0.0f, 0.5f, 0.0f), 0.35f, {}};
  for (glm::vec3 p : box.positions) b.points.push_back(p + glm::vec3(0.0f, 0.5f, 0.0f));
  return b;
}

TEST(ShadowRegion, BoundsHoldTheShadowAndRefuseLightsBelowTheCasters) {
  Receiver plane;
  plane.size = {10.0f, 10.0f};
  const CasterBounds b = box_over_plane();
  LightPart part;
  part.position = {0.5f, 2.0f, 0.0f};
  part.sub_light_size = 0.2f;
  const PartGpu g = fit_part(part, b, 512);
  ShadowRegion r;
  ASSERT_TRUE(receiver_shadow_region(plane, {g}, b, 1.0f, 1.5f, r));
  // The hard shadow of the box's corners from the part's centre lies inside.
  for (const glm::vec3& X : b.points) {
    const glm::vec3 P = part.position + (X - part.position) * (part.position.y / (part.position.y - X.y));
    const glm::vec2 q(glm::dot(P - r.origin, r.u), glm::dot(P - r.origin, r.v));
    EXPECT_GE(q.x, r.lo.x);
    EXPECT_GE(q.y, r.lo.y);
    EXPECT_LE(q.x, r.hi.x);
    EXPECT_LE(q.y, r.hi.y);
  }
  // Not the whole plane: the shadow falls on the far side of the box from the light.
  EXPECT_LT(r.hi.x - r.lo.x, 3.0f);
  // A light below the casters' top gives no bound.
  part.position = {2.0f, 0.6f, 0.0f};
  EXPECT_FALSE(receiver_shadow_region(plane, {fit_part(part, b, 512)}, b, 1.0f, 1.5f, r));
  // An unknown filter reach gives none either.
  part.position = {0.5f, 2.0f, 0.0f};
  EXPECT_FALSE(receiver_shadow_region(plane, {g}, b, -1.0f, 1.5f, r));
}

// How many shadows of `points` on the plane y = 0, cast from a 31 x 31 grid of points over a
// Rect light (its corners and edges included), fall outside the region.
int shadows_outside(const ShadowRegion& r, const Light& light, const std::vector<glm::vec3>& points) {
  glm::vec3 u, v;
  light_axes(light.normal, u, v);
  int outside = 0;
  for (int j = 0; j <= 30; ++j)
    for (int i = 0; i <= 30; ++i) {
      const glm::vec3 L = light.center + u * (light.size.x * (i / 30.0f - 0.5f)) +
                          v * (light.size.y * (j / 30.0f - 0.5f));
      for (const glm::vec3& X : points) {
        const glm::vec3 P = L + (X - L) * (L.y / (L.y - X.y));
        const glm::vec2 q(glm::dot(P - r.origin, r.u), glm::dot(P - r.origin, r.v));
        outside += q.x < r.lo.x || q.y < r.lo.y || q.x > r.hi.x || q.y > r.hi.y;
      }
    }
  return outside;
}

// Every point of the light casts its shadow inside the region, also where a part does not sit
// at its cell's centre (a jittered light: a cell's far corner can be a whole cell diagonal from
// its part) and where the light is tilted, so that a cell's corner leaves the cube of 0.75
// times the sub-light width around its part. The region takes the ball that holds each part's
// cell (LightPart::sub_light_reach) where that is wider; with the cube alone 11184 of these
// corner shadows fell outside.
TEST(ShadowRegion, HoldsTheShadowOfEveryPointOfAJitteredTiltedLight) {
  Receiver plane;
  plane.size = {10.0f, 10.0f};
  const CasterBounds b = box_over_plane();
  Light light;
  light.type = Light::Type::Rect;
  light.pattern = Light::Pattern::Jittered;
  light.center = {0.4f, 2.0f, 0.1f};
  light.normal = glm::normalize(glm::vec3(0.35f, -1.0f, 0.25f));
  light.size = {0.9f, 0.9f};
  int outside = 0;
  for (const int n : {2, 3, 4, 6, 9, 16})
    for (unsigned seed = 1; seed < 40; ++seed) {
      light.seed = seed;
      std::vector<PartGpu> parts;
      for (const LightPart& p : split_light(light, n)) parts.push_back(fit_part(p, b, 512));
      ShadowRegion r;
      // No filter reach and no normal offset: the bilinear 2 texels are all the margin.
      ASSERT_TRUE(receiver_shadow_region(plane, parts, b, 0.0f, 0.0f, r));
      outside += shadows_outside(r, light, b.points);
    }
  EXPECT_EQ(outside, 0);
}

// A sphere's vertices bound its shadow more tightly than its bounding box's corners (the
// region projects the casters' own vertices when there are few enough), and every point of
// the light still casts the sphere's shadow inside: analytic_overlap's region went from 2.07 x
// 1.64 to 1.71 x 1.23 m with it.
TEST(ShadowRegion, FewCasterVerticesBoundTheShadowByTheirOwnShadows) {
  Receiver plane;
  plane.size = {10.0f, 10.0f};
  const Mesh sphere = make_sphere(0.2f, 32);
  CasterBounds by_vertex{glm::vec3(0.0f, 0.5f, 0.0f), 0.2f, {}};
  for (glm::vec3 p : sphere.positions) by_vertex.points.push_back(p + by_vertex.center);
  CasterBounds by_box = by_vertex;
  by_box.points.clear();
  for (int k = 0; k < 8; ++k)
    by_box.points.push_back(by_vertex.center + 0.2f * glm::vec3(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1));
  Light light;
  light.type = Light::Type::Rect;
  light.center = {0.4f, 1.6f, 0.1f};
  light.size = {0.8f, 0.8f};
  std::vector<PartGpu> parts;
  for (const LightPart& p : split_light(light, 16)) parts.push_back(fit_part(p, by_vertex, 512));
  ShadowRegion tight, loose;
  ASSERT_TRUE(receiver_shadow_region(plane, parts, by_vertex, 0.0f, 0.0f, tight));
  ASSERT_TRUE(receiver_shadow_region(plane, parts, by_box, 0.0f, 0.0f, loose));
  const glm::vec2 a = tight.hi - tight.lo, b = loose.hi - loose.lo;
  std::printf("sphere's region %.3f x %.3f, its box's %.3f x %.3f\n", a.x, a.y, b.x, b.y);
  EXPECT_LT(a.x * a.y, 0.8f * b.x * b.y);
  EXPECT_EQ(shadows_outside(tight, light, by_vertex.points), 0);
}

// A viewer's technique switch (Renderer::set_technique): the picture is the one a renderer made
// with that technique gives, the meshes are not uploaded again, and a bad switch changes nothing.
TEST(TechniqueSwitch, GivesTheSameFrameAsANewRendererWithoutUploadingTheMeshes) {
  test::gl_context();
  Scene s = test::sphere_over_plane(64, 0.5f, 0.25f, 0.8f, 4, "sampled");
  s.render.shadow_cache = false;
  Renderer r(s);
  const Frame sampled = r.render();
  const std::uint64_t uploads = r.stats().mesh_uploads;
  EXPECT_EQ(uploads, 2u);  // the sphere and the receiver
  for (const char* name : {"hard", "pcss", "fuzzy", "sampled"}) {
    SCOPED_TRACE(name);
    r.set_technique(name, s.render.technique_options);
    const Frame switched = r.render();
    Scene s2 = s;
    s2.render.technique = name;
    const Frame fresh = Renderer(s2).render();
    EXPECT_EQ(switched.shadow, fresh.shadow);
    EXPECT_EQ(switched.composite, fresh.composite);
    EXPECT_EQ(r.stats().technique, name);
  }
  EXPECT_EQ(r.render().shadow, sampled.shadow);
  EXPECT_EQ(r.stats().mesh_uploads, uploads);
  EXPECT_EQ(r.stats().technique_builds, 5u);
  // An unknown technique, or a fuzzy system that is not there: InputError, the old one stays.
  EXPECT_THROW(r.set_technique("umbra", s.render.technique_options), InputError);
  Parameters bad = s.render.technique_options;
  bad.set("fis", std::string("/nonexistent/system.fll"));
  EXPECT_THROW(r.set_technique("fuzzy", bad), InputError);
  EXPECT_EQ(r.stats().technique, "sampled");
  EXPECT_EQ(r.render().shadow, sampled.shadow);
}

}  // namespace
}  // namespace fss
