// Benchmark models at exact triangle counts: weld, midpoint subdivision, meshoptimizer
// simplification, an exact-count fix-up, and a PLY cache.
#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <numeric>
#include <queue>
#include <unordered_map>

#include <fmt/format.h>
#include <meshoptimizer.h>

#include "fss/tools/bench.h"
#include "bench/bench_models.h"
#include "fss/error.h"
#include "fss/io.h"

namespace fss {

const std::vector<BenchModelSpec>& paper_models() {
  // Table 1 of the paper. The stand-ins: the paper's Elephant and Bunny have CGAL
  // counterparts; Lucy, Dog and Boboboy do not ship with CGAL, so the armadillo, the bunny
  // and the elephant, subdivided twice, stand in at their counts.
  static const std::vector<BenchModelSpec> models = {
      {"Elephant", "refined_elephant.off", 39290, 112.35},
      {"Bunny", "bunny00.off", 69451, 98.36},
      {"Lucy", "armadillo.off", 525000, 82.44},
      {"Dog", "bunny00.off", 871414, 77.36},
      {"Boboboy", "refined_elephant.off", 1257756, 62.78},
  };
  return models;
}

namespace {

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

float triangle_area2(const Mesh& m, std::size_t t) {
  const glm::vec3& a = m.positions[m.indices[3 * t]];
  const glm::vec3& b = m.positions[m.indices[3 * t + 1]];
  const glm::vec3& c = m.positions[m.indices[3 * t + 2]];
  return glm::length(glm::cross(b - a, c - a));
}

// Splits triangle t at the midpoint of its edge k (from corner k to corner k+1) into two,
// both keeping the winding: (a, b, c) -> (a, m, c) and (m, b, c).
void split_edge(Mesh& mesh, std::size_t t, int k) {
  const std::uint32_t a = mesh.indices[3 * t + k], b = mesh.indices[3 * t + (k + 1) % 3],
                      c = mesh.indices[3 * t + (k + 2) % 3];
  const auto m = static_cast<std::uint32_t>(mesh.positions.size());
  mesh.positions.push_back(0.5f * (mesh.positions[a] + mesh.positions[b]));
  mesh.indices[3 * t] = a;
  mesh.indices[3 * t + 1] = m;
  mesh.indices[3 * t + 2] = c;
  mesh.indices.insert(mesh.indices.end(), {m, b, c});
}

// Adds exactly `extra` triangles without T-junctions: a centroid split (1 -> 3) of the
// largest triangles adds 2 each; an odd remainder splits one boundary triangle at the
// midpoint of its boundary edge (1 -> 2). Returns how many were added.
std::size_t add_triangles(Mesh& mesh, std::size_t extra) {
  std::size_t added = 0;
  if (extra % 2 == 1) {
    std::unordered_map<std::uint64_t, int> uses;
    uses.reserve(mesh.indices.size());
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
      for (int k = 0; k < 3; ++k)
        ++uses[edge_key(mesh.indices[3 * t + k], mesh.indices[3 * t + (k + 1) % 3])];
    for (std::size_t t = 0; t < mesh.triangle_count() && added == 0; ++t) {
      for (int k = 0; k < 3; ++k) {
        if (uses[edge_key(mesh.indices[3 * t + k], mesh.indices[3 * t + (k + 1) % 3])] != 1) continue;
        split_edge(mesh, t, k);
        added = 1;
        break;
      }
    }
    if (added == 0 && mesh.triangle_count() > 0) {
      // A closed mesh has an even count; the one way to add a single triangle is to split the
      // largest triangle at the midpoint of its longest edge and leave the neighbour across
      // that edge as it is: a T-junction, its vertex on the neighbour's edge (to rounding).
      std::size_t t = 0;
      for (std::size_t i = 1; i < mesh.triangle_count(); ++i)
        if (triangle_area2(mesh, i) > triangle_area2(mesh, t)) t = i;
      int k = 0;
      float longest = -1.0f;
      for (int e = 0; e < 3; ++e) {
        const float len = glm::length(mesh.positions[mesh.indices[3 * t + (e + 1) % 3]] -
                                      mesh.positions[mesh.indices[3 * t + e]]);
        if (len > longest) longest = len, k = e;
      }
      split_edge(mesh, t, k);
      added = 1;
    }
  }
  const std::size_t splits = (extra - added) / 2;
  if (splits == 0) return added;
  // The largest triangles, so the new slivers are as fat as possible.
  std::vector<std::size_t> order(mesh.triangle_count());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const std::size_t k = std::min(splits, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(),
                    [&](std::size_t x, std::size_t y) { return triangle_area2(mesh, x) > triangle_area2(mesh, y); });
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t t = order[i];
    const std::uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1], c = mesh.indices[3 * t + 2];
    const auto m = static_cast<std::uint32_t>(mesh.positions.size());
    mesh.positions.push_back((mesh.positions[a] + mesh.positions[b] + mesh.positions[c]) / 3.0f);
    mesh.indices[3 * t + 2] = m;  // (a, b, m)
    mesh.indices.insert(mesh.indices.end(), {b, c, m, c, a, m});
    added += 2;
  }
  return added;
}

}  // namespace

Mesh subdivide_midpoint(const Mesh& mesh) {
  Mesh out;
  out.positions = mesh.positions;
  out.indices.reserve(mesh.indices.size() * 4);
  std::unordered_map<std::uint64_t, std::uint32_t> midpoint;
  midpoint.reserve(mesh.indices.size() * 3 / 2);
  auto mid = [&](std::uint32_t a, std::uint32_t b) {
    auto [it, fresh] = midpoint.try_emplace(edge_key(a, b), 0u);
    if (fresh) {
      it->second = static_cast<std::uint32_t>(out.positions.size());
      out.positions.push_back(0.5f * (mesh.positions[a] + mesh.positions[b]));
    }
    return it->second;
  };
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const auto a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
    const auto ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    out.indices.insert(out.indices.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
  }
  compute_vertex_normals(out);
  return out;
}

Mesh resize_to_triangle_count(const Mesh& mesh, std::size_t target, ResizeReport* report) {
  if (target == 0) throw InputError("resize_to_triangle_count: the target count must be positive");
  ResizeReport r;
  r.source_triangles = mesh.triangle_count();
  Mesh m = weld_positions(mesh);
  while (m.triangle_count() < target) {
    m = subdivide_midpoint(m);
    ++r.subdivisions;
  }
  if (m.triangle_count() > target) {
    std::vector<std::uint32_t> dst(m.indices.size());
    // No error limit (FLT_MAX): the count is what the benchmark is about.
    const std::size_t n = meshopt_simplify(dst.data(), m.indices.data(), m.indices.size(),
                                           &m.positions[0].x, m.positions.size(), sizeof(glm::vec3),
                                           3 * target, std::numeric_limits<float>::max(), 0,
                                           &r.simplify_error);
    dst.resize(n);
    m.indices = std::move(dst);
    drop_unused_vertices(m);
  }
  r.simplified_triangles = m.triangle_count();
  if (m.triangle_count() < target) add_triangles(m, target - m.triangle_count());
  compute_vertex_normals(m);
  r.triangles = m.triangle_count();
  if (report) *report = r;
  return m;
}

void write_ply(const std::filesystem::path& path, const Mesh& mesh, const std::string& comment) {
  std::string out = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment {}\nelement vertex {}\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "element face {}\nproperty list uchar int vertex_indices\nend_header\n",
      comment, mesh.positions.size(), mesh.triangle_count());
  const std::size_t header = out.size();
  out.resize(header + mesh.positions.size() * 24 + mesh.triangle_count() * 13);
  char* p = out.data() + header;
  // x86 and ARM are little-endian, as the format line says.
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::vec3 n = i < mesh.normals.size() ? mesh.normals[i] : glm::vec3(0.0f, 1.0f, 0.0f);
    std::memcpy(p, &mesh.positions[i], 12);
    std::memcpy(p + 12, &n, 12);
    p += 24;
  }
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    *p++ = 3;
    std::memcpy(p, &mesh.indices[3 * t], 12);
    p += 12;
  }
  write_file_atomic(path, out, Commit::now);  // a cache of built models, kept for later runs
}

bool read_ply_header(const std::filesystem::path& path, std::string& comment, std::size_t& faces) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string line;
  if (!std::getline(in, line) || line != "ply") return false;
  comment.clear();
  faces = 0;
  bool have_comment = false, have_faces = false;
  while (std::getline(in, line) && line != "end_header") {
    if (!have_comment && line.rfind("comment ", 0) == 0) {
      comment = line.substr(8);
      have_comment = true;
    } else if (line.rfind("element face ", 0) == 0) {
      faces = std::stoull(line.substr(13));
      have_faces = true;
    }
  }
  return have_faces && line == "end_header";
}

}  // namespace fss
