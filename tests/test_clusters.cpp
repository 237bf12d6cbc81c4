// The camera pass's clusters (src/shading/clusters.cpp; docs/rendering.md, "Clusters"): the
// clustered index buffer holds exactly the mesh's triangles, and leaving out the clusters
// outside the view or turned away changes no pixel while the GL is handed fewer triangles.
#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "fss/mesh.h"
#include "fss/renderer.h"
#include "shading/clusters.h"
#include "test_util.h"

namespace fss {
namespace {

// Each triangle with its smallest index first (the same winding), sorted.
std::vector<std::array<std::uint32_t, 3>> triangles(const std::vector<std::uint32_t>& idx) {
  std::vector<std::array<std::uint32_t, 3>> t;
  for (std::size_t i = 0; i + 2 < idx.size(); i += 3) {
    std::array<std::uint32_t, 3> a{idx[i], idx[i + 1], idx[i + 2]};
    std::rotate(a.begin(), std::min_element(a.begin(), a.end()), a.end());
    t.push_back(a);
  }
  std::sort(t.begin(), t.end());
  return t;
}

// CGAL's refined elephant (closed, 39K triangles: the GL culls its back faces) standing on the plane
// under the sphere scene's light, seen from the side in perspective.
Scene cluster_scene(const std::string& technique, bool culling) {
  Scene s = test::sphere_over_plane(96, 0.45f, 0.25f, 0.8f, 16, technique);
  test::view_sphere_from_the_side(s);
  s.camera.target = {0.0f, 0.25f, 0.0f};
  s.objects[0].shape = Object::Shape::Mesh;
  s.objects[0].mesh = test::data_dir() / "meshes" / "refined_elephant.off";
  s.objects[0].fit_height = 0.5f;
  s.objects[0].position = {0.0f, 0.0f, 0.0f};
  s.render.cluster_culling = culling;
  return s;
}

void expect_same_frame(const Frame& a, const Frame& b, const std::string& what) {
  ASSERT_EQ(a.composite.size(), b.composite.size()) << what;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.composite.size(); ++i) differ += a.composite[i] != b.composite[i];
  EXPECT_EQ(differ, 0u) << what;
  EXPECT_EQ(a.shadow, b.shadow) << what;
  EXPECT_EQ(a.mask, b.mask) << what;
}

}  // namespace

TEST(Clusters, HoldTheMeshsTrianglesWithTheirWinding) {
  const Mesh m = make_sphere(1.0f, 64);
  const shading::ClusteredMesh c = shading::build_clusters(m);
  EXPECT_EQ(triangles(c.indices), triangles(m.indices));
  // Contiguous, in order, at most 124 triangles each, covering the buffer.
  std::uint32_t next = 0;
  for (const shading::Cluster& k : c.clusters) {
    EXPECT_EQ(k.first, next);
    EXPECT_GT(k.count, 0u);
    EXPECT_LE(k.count, 3u * 124u);
    EXPECT_EQ(k.count % 3, 0u);
    next += k.count;
  }
  EXPECT_EQ(next, c.indices.size());
  EXPECT_GE(c.clusters.size(), m.triangle_count() / 124);
}

// A camera that sees the whole model from outside hands the GL little more than its front
// half; the back half's clusters go. Measured: 0.70 of the elephant's 88.9K triangles drawn
// (937 clusters; those along the silhouette, legs and trunk hold both halves), 0.71 mirrored,
// 0.06 with most of it out of the picture.
TEST(Clusters, LeaveOutTheBackHalfAndChangeNoPixel) {
  test::gl_context();
  for (const char* technique : {"hard", "sampled", "fuzzy"}) {
    Renderer on(cluster_scene(technique, true)), off(cluster_scene(technique, false));
    const Frame a = on.render(), b = off.render();
    expect_same_frame(a, b, technique);
    EXPECT_EQ(off.stats().camera_triangles, off.stats().scene_triangles) << technique;
    EXPECT_LT(on.stats().camera_triangles, 0.8 * on.stats().scene_triangles) << technique;
    EXPECT_GT(on.stats().camera_triangles, 0.4 * on.stats().scene_triangles) << technique;
  }
}

// Most of the model out of the picture: its clusters there go too. A mirroring motion (the GL
// then culls the other winding) keeps every pixel as well.
TEST(Clusters, FrustumAndMirroredMotionChangeNoPixel) {
  test::gl_context();
  Scene s_on = cluster_scene("sampled", true), s_off = cluster_scene("sampled", false);
  for (Scene* s : {&s_on, &s_off}) s->camera.target = {0.35f, 0.25f, -0.35f};
  Renderer on(s_on), off(s_off);
  expect_same_frame(on.render(), off.render(), "half out of view");
  EXPECT_LT(on.stats().camera_triangles, 0.45 * on.stats().scene_triangles);
  // Mirrored in x: the model's winding turned round.
  const glm::mat4 mirror = glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f));
  Renderer m_on(cluster_scene("sampled", true)), m_off(cluster_scene("sampled", false));
  m_on.set_object_transform(0, mirror);
  m_off.set_object_transform(0, mirror);
  const Frame a = m_on.render(), b = m_off.render();
  expect_same_frame(a, b, "mirrored");
  EXPECT_LT(m_on.stats().camera_triangles, 0.8 * m_on.stats().scene_triangles);
}

// While the maps are reused the surface cache draws an object's triangles in two draws; the
// first (the triangles its vertices answer) keeps the clusters. A camera-only move later, the
// frame is the same with or without them.
TEST(Clusters, ReusedMapsChangeNoPixel) {
  test::gl_context();
  for (const char* technique : {"sampled", "fuzzy"}) {
    Renderer on(cluster_scene(technique, true)), off(cluster_scene(technique, false));
    on.render();
    off.render();
    Camera moved = cluster_scene(technique, true).camera;
    moved.position += glm::vec3(0.02f, 0.01f, -0.02f);
    on.set_camera(moved);
    off.set_camera(moved);
    const Frame a = on.render(), b = off.render();
    EXPECT_EQ(on.stats().shadow_passes, 1u) << technique;
    EXPECT_GT(on.stats().surface_cache_samples, 0u) << technique;
    expect_same_frame(a, b, technique);
    EXPECT_EQ(off.stats().camera_triangles, off.stats().scene_triangles) << technique;
    EXPECT_LT(on.stats().camera_triangles, 0.8 * on.stats().scene_triangles) << technique;
  }
}

}  // namespace fss
