// Welding by position (meshoptimizer's vertex remap) and dropping unused vertices: what the
// shadow casters' simplification (src/shadowmaps/caster_lod.cpp) and the benchmark models need
// to see one connected surface where a file splits vertices at normal or uv seams.
#include <algorithm>
#include <limits>

#include <meshoptimizer.h>

#include "fss/mesh.h"

namespace fss {

void drop_unused_vertices(Mesh& mesh) {
  constexpr auto kUnset = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> remap(mesh.positions.size(), kUnset);
  std::vector<glm::vec3> pos;
  pos.reserve(mesh.positions.size());
  for (auto& i : mesh.indices) {
    if (remap[i] == kUnset) {
      remap[i] = static_cast<std::uint32_t>(pos.size());
      pos.push_back(mesh.positions[i]);
    }
    i = remap[i];
  }
  mesh.positions = std::move(pos);
  mesh.normals.clear();
  mesh.uvs.clear();
}

Mesh weld_positions(const Mesh& mesh, bool normals) {
  std::vector<unsigned> remap(mesh.positions.size());
  const std::size_t unique = meshopt_generateVertexRemap(
      remap.data(), mesh.indices.data(), mesh.indices.size(), mesh.positions.data(),
      mesh.positions.size(), sizeof(glm::vec3));
  Mesh out;
  out.positions.resize(unique);
  meshopt_remapVertexBuffer(out.positions.data(), mesh.positions.data(), mesh.positions.size(),
                            sizeof(glm::vec3), remap.data());
  out.indices.resize(mesh.indices.size());
  meshopt_remapIndexBuffer(out.indices.data(), mesh.indices.data(), mesh.indices.size(), remap.data());
  // Welding can collapse a triangle onto itself; such a triangle has no area to draw.
  std::vector<std::uint32_t> kept;
  kept.reserve(out.indices.size());
  for (std::size_t t = 0; t + 2 < out.indices.size(); t += 3) {
    const auto a = out.indices[t], b = out.indices[t + 1], c = out.indices[t + 2];
    if (a != b && b != c && a != c) kept.insert(kept.end(), {a, b, c});
  }
  out.indices = std::move(kept);
  drop_unused_vertices(out);
  if (normals) compute_vertex_normals(out);
  return out;
}

Closure mesh_closure(const Mesh& mesh) {
  if (mesh.indices.empty()) return Closure::Open;
  const Mesh w = weld_positions(mesh, false);
  if (w.triangle_count() != mesh.triangle_count()) return Closure::Open;  // degenerate faces
  std::vector<std::uint64_t> edges;
  edges.reserve(w.indices.size());
  for (std::size_t t = 0; t + 2 < w.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k)
      edges.push_back(static_cast<std::uint64_t>(w.indices[t + k]) << 32 |
                      w.indices[t + (k + 1) % 3]);
  std::sort(edges.begin(), edges.end());
  // Every directed edge as often as its reverse: no border, and the faces on either side of
  // each edge agree on the orientation. An edge may join four faces (two sheets touching, as
  // simplification leaves now and then) as long as they pair up.
  for (auto it = edges.begin(); it != edges.end();) {
    const auto run = std::upper_bound(it, edges.end(), *it);
    const std::uint64_t reverse = (*it << 32) | (*it >> 32);
    const auto back = std::equal_range(edges.begin(), edges.end(), reverse);
    if (back.second - back.first != run - it) return Closure::Open;
    it = run;
  }
  // Signed volume (divergence theorem), relative to the centre so that precision holds.
  const glm::dvec3 o = 0.5 * (glm::dvec3(w.min_corner()) + glm::dvec3(w.max_corner()));
  double volume = 0.0;
  for (std::size_t t = 0; t + 2 < w.indices.size(); t += 3) {
    const glm::dvec3 a = glm::dvec3(w.positions[w.indices[t]]) - o;
    const glm::dvec3 b = glm::dvec3(w.positions[w.indices[t + 1]]) - o;
    const glm::dvec3 c = glm::dvec3(w.positions[w.indices[t + 2]]) - o;
    volume += glm::dot(a, glm::cross(b, c));
  }
  if (volume == 0.0) return Closure::Open;
  return volume > 0.0 ? Closure::Outward : Closure::Inward;
}

}  // namespace fss
