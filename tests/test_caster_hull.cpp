// The casters' convex hull (shadowmaps/caster_hull.h): its vertices are points of the input,
// and every extreme the frusta and the shadow region take over the points is the same over
// them, so the maps and the region do not change.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "fss/lights.h"
#include "fss/mesh.h"
#include "fss/scene.h"
#include "shadowmaps/caster_hull.h"
#include "shadowmaps/shadow_maps.h"
#include "shadowmaps/shadow_region.h"

namespace fss {
namespace {

// A bumpy sphere: not convex, so most of its vertices lie inside its hull.
std::vector<glm::vec3> bumpy_points(int segments) {
  std::vector<glm::vec3> pts = make_sphere(0.4f, segments).positions;
  for (glm::vec3& p : pts)
    p = p * (1.0f + 0.3f * std::sin(17.0f * p.x) * std::sin(13.0f * p.y) * std::sin(11.0f * p.z)) +
        glm::vec3(0.1f, 0.6f, -0.2f);
  return pts;
}

std::vector<glm::vec3> pick(const std::vector<glm::vec3>& pts, const std::vector<std::uint32_t>& ids) {
  std::vector<glm::vec3> out;
  for (std::uint32_t i : ids) out.push_back(pts.at(i));
  return out;
}

TEST(CasterHull, VerticesAreInputPointsAndHoldEveryExtreme) {
  const std::vector<glm::vec3> pts = bumpy_points(64);
  const std::vector<std::uint32_t> ids = convex_hull_vertices(pts);
  ASSERT_GE(ids.size(), 4u);
  EXPECT_LT(ids.size(), pts.size() / 2) << "a bumpy sphere keeps most of its points inside";
  EXPECT_EQ(std::set<std::uint32_t>(ids.begin(), ids.end()).size(), ids.size()) << "no repeats";
  for (std::uint32_t i : ids) ASSERT_LT(i, pts.size());
  const std::vector<glm::vec3> hull = pick(pts, ids);
  // The support function in any direction is reached at a hull vertex: exactly the same
  // maximum, since it is the same point.
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  for (int k = 0; k < 500; ++k) {
    const glm::vec3 d(g(rng), g(rng), g(rng));
    float all = std::numeric_limits<float>::lowest(), sub = all;
    for (const glm::vec3& p : pts) all = std::max(all, glm::dot(p, d));
    for (const glm::vec3& p : hull) sub = std::max(sub, glm::dot(p, d));
    EXPECT_EQ(sub, all) << "direction " << k;
  }
}

TEST(CasterHull, FlatOrTinyInputKeepsEveryPoint) {
  std::vector<glm::vec3> flat;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) flat.emplace_back(0.1f * i, 0.0f, 0.1f * j);
  EXPECT_EQ(convex_hull_vertices(flat).size(), flat.size());
  const std::vector<glm::vec3> three = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_EQ(convex_hull_vertices(three).size(), 3u);
  EXPECT_TRUE(convex_hull_vertices({}).empty());
}

TEST(CasterHull, SameFrustaAndShadowRegionAsEveryVertex) {
  // Enough vertices that projecting each of them from every part's sub-light corners is more
  // than the region's budget (it falls back to their bounding box), and few enough on the
  // hull that it is not.
  const std::vector<glm::vec3> pts = bumpy_points(160);
  CasterBounds all{glm::vec3(0.0f), 0.0f, pts};
  CasterBounds hull{glm::vec3(0.0f), 0.0f, pick(pts, convex_hull_vertices(pts))};
  for (CasterBounds* b : {&all, &hull}) {
    const std::vector<glm::vec3>* sets[1] = {&b->points};
    bounding_sphere(sets, b->center, b->radius);
  }
  EXPECT_EQ(hull.center, all.center);
  EXPECT_EQ(hull.radius, all.radius);
  Light light;
  light.type = Light::Type::Rect;
  light.center = {-1.2f, 2.5f, 0.8f};
  light.normal = -light.center;
  light.size = {0.8f, 0.8f};
  const std::vector<LightPart> parts = split_light(light, 16);
  std::vector<PartGpu> ga, gh;
  for (const LightPart& p : parts) {
    float ca = 0.0f, ch = 0.0f;
    ga.push_back(fit_part(p, all, 1024, &ca));
    gh.push_back(fit_part(p, hull, 1024, &ch));
    EXPECT_EQ(ch, ca);
    EXPECT_EQ(0, std::memcmp(&ga.back(), &gh.back(), sizeof(PartGpu))) << "the same frustum, bit for bit";
  }
  Receiver plane;
  plane.size = {10.0f, 10.0f};
  ShadowRegion ra, rh;
  ASSERT_TRUE(receiver_shadow_region(plane, ga, all, 129.0f, 1.5f, ra));
  ASSERT_TRUE(receiver_shadow_region(plane, gh, hull, 129.0f, 1.5f, rh));
  // The vertex count decides whether the region projects the vertices or their box: with
  // every vertex of this sphere it is the box, with the hull's the vertices themselves, which
  // bound the shadow more tightly and still hold it (ShadowRegion tests).
  ASSERT_GT(all.points.size() * parts.size() * 8, std::size_t(1) << 20);
  ASSERT_LE(hull.points.size() * parts.size() * 8, std::size_t(1) << 20);
  EXPECT_LT((rh.hi.x - rh.lo.x) * (rh.hi.y - rh.lo.y), 0.95f * (ra.hi.x - ra.lo.x) * (ra.hi.y - ra.lo.y));
  EXPECT_GE(rh.lo.x, ra.lo.x);
  EXPECT_GE(rh.lo.y, ra.lo.y);
  EXPECT_LE(rh.hi.x, ra.hi.x);
  EXPECT_LE(rh.hi.y, ra.hi.y);
}

}  // namespace
}  // namespace fss
