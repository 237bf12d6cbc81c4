#include "clusters.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <meshoptimizer.h>

namespace fss::shading {

namespace {

// meshoptimizer's suggested sizes for GPU clusters. On the 1.26M-triangle bench model seen
// whole: 13.2K clusters, 56% of the triangles drawn in about 750 ranges. Halving the sizes
// (64 triangles) drew 54%, quartering them (32) 51% in 1200 ranges, a cone weight of 0.9
// 54%: no measurable change in frame time, so the suggested sizes stay.
constexpr std::size_t kMaxVertices = 64;
constexpr std::size_t kMaxTriangles = 124;  // meshoptimizer wants a multiple of 4
constexpr float kConeWeight = 0.5f;

// A cluster counts as back-facing only with this much angle to spare (radians, half a degree):
// the GL decides a triangle's facing from its projected corners in floats, so a triangle
// within a hair of edge-on stays drawn.
constexpr float kFacingMargin = 0.0087f;

}  // namespace

ClusteredMesh build_clusters(const Mesh& mesh) {
  ClusteredMesh out;
  const std::size_t index_count = mesh.indices.size();
  if (index_count == 0) return out;
  const std::size_t vertex_count = mesh.positions.size();
  const float* positions = &mesh.positions[0].x;
  // Vertex-cache order first: meshopt_buildMeshlets grows clusters from it, and each cluster's
  // triangles keep it.
  std::vector<std::uint32_t> ordered(index_count);
  meshopt_optimizeVertexCache(ordered.data(), mesh.indices.data(), index_count, vertex_count);
  const std::size_t bound = meshopt_buildMeshletsBound(index_count, kMaxVertices, kMaxTriangles);
  std::vector<meshopt_Meshlet> meshlets(bound);
  std::vector<unsigned int> meshlet_vertices(bound * kMaxVertices);
  std::vector<unsigned char> meshlet_triangles(bound * kMaxTriangles * 3);
  meshlets.resize(meshopt_buildMeshlets(meshlets.data(), meshlet_vertices.data(),
                                        meshlet_triangles.data(), ordered.data(), index_count,
                                        positions, vertex_count, sizeof(glm::vec3), kMaxVertices,
                                        kMaxTriangles, kConeWeight));
  out.indices.reserve(index_count);
  out.clusters.reserve(meshlets.size());
  std::vector<std::uint32_t> local, local_ordered;
  for (const meshopt_Meshlet& m : meshlets) {
    const meshopt_Bounds b = meshopt_computeMeshletBounds(
        &meshlet_vertices[m.vertex_offset], &meshlet_triangles[m.triangle_offset],
        m.triangle_count, positions, vertex_count, sizeof(glm::vec3));
    Cluster c;
    c.center = {b.center[0], b.center[1], b.center[2]};
    c.radius = b.radius;
    c.apex = {b.cone_apex[0], b.cone_apex[1], b.cone_apex[2]};
    c.axis = {b.cone_axis[0], b.cone_axis[1], b.cone_axis[2]};
    // meshopt's cutoff is sin(a) for normals within a of the axis (1: too wide to cull); the
    // test below takes sin(a + margin).
    c.cutoff = b.cone_cutoff >= 1.0f ? 2.0f : [&] {
      const float a = std::asin(std::clamp(b.cone_cutoff, -1.0f, 1.0f)) + kFacingMargin;
      return a >= 1.5707963f ? 2.0f : std::sin(a);
    }();
    c.first = static_cast<std::uint32_t>(out.indices.size());
    c.count = 3 * m.triangle_count;
    local.resize(c.count);
    for (std::uint32_t k = 0; k < c.count; ++k)
      local[k] = meshlet_vertices[m.vertex_offset + meshlet_triangles[m.triangle_offset + k]];
    local_ordered.resize(c.count);
    meshopt_optimizeVertexCache(local_ordered.data(), local.data(), local.size(), vertex_count);
    out.indices.insert(out.indices.end(), local_ordered.begin(), local_ordered.end());
    out.clusters.push_back(c);
  }
  return out;
}

void select_clusters(const std::vector<Cluster>& clusters, const glm::mat4& object_to_clip,
                     bool back_faces, ClusterDraw& out) {
  out.counts.clear();
  out.offsets.clear();
  out.triangles = 0;
  // The frustum's planes in object space (Gribb and Hartmann 2001): a point is inside where
  // (row 3 +- row k) . (p, 1) >= 0, k = 0, 1, 2.
  const glm::mat4 t = glm::transpose(object_to_clip);
  glm::vec4 planes[6];
  for (int k = 0; k < 3; ++k) {
    planes[2 * k] = t[3] + t[k];
    planes[2 * k + 1] = t[3] - t[k];
  }
  float lengths[6];
  for (int k = 0; k < 6; ++k) lengths[k] = glm::length(glm::vec3(planes[k]));
  // The eye: the point that the camera maps onto clip space's (0, 0, 1, 0), in doubles (a
  // near plane close to the eye makes the matrix badly conditioned).
  const glm::dvec4 e = glm::inverse(glm::dmat4(object_to_clip)) * glm::dvec4(0.0, 0.0, 1.0, 0.0);
  const double scale = std::max({std::abs(e.x), std::abs(e.y), std::abs(e.z)});
  const bool finite_eye = std::abs(e.w) > 1e-9 * scale;
  const glm::vec3 eye = finite_eye ? glm::vec3(glm::dvec3(e) / e.w) : glm::vec3(0.0f);
  const bool cones = back_faces && finite_eye;
  std::uint32_t run_first = 0, run_count = 0;
  auto flush = [&] {
    if (run_count == 0) return;
    out.counts.push_back(static_cast<int>(run_count));
    out.offsets.push_back(
        reinterpret_cast<const void*>(static_cast<std::uintptr_t>(run_first) * sizeof(std::uint32_t)));
    out.triangles += run_count / 3;
    run_count = 0;
  };
  for (const Cluster& c : clusters) {
    bool shows = true;
    for (int k = 0; k < 6 && shows; ++k)
      shows = glm::dot(glm::vec3(planes[k]), c.center) + planes[k].w >= -c.radius * lengths[k];
    if (shows && cones && c.cutoff <= 1.0f) {
      // meshopt's perspective test: every triangle turned away when the direction from the
      // eye to the cone's apex lies within (90 degrees - a) of the axis.
      const glm::vec3 d = c.apex - eye;
      const float len = glm::length(d);
      shows = !(len > 0.0f && glm::dot(d, c.axis) >= c.cutoff * len);
    }
    if (!shows) {
      flush();
      continue;
    }
    if (run_count == 0) run_first = c.first;
    run_count += c.count;
  }
  flush();
}

}  // namespace fss::shading
