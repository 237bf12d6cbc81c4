#pragma once
// How `fss bench` builds its models (private to fss::tools; tests and the micro-benchmarks in
// bench/ use it through the source tree): midpoint subdivision, resizing to an exact triangle
// count with meshoptimizer, and the PLY cache of the built meshes. Welding is the core's
// fss::weld_positions (fss/mesh.h).
#include <cstddef>
#include <filesystem>
#include <string>

#include "fss/mesh.h"
#include "fss/scene.h"
#include "fss/tools/bench.h"

namespace fss {

// Midpoint subdivision: every triangle becomes four, edge midpoints shared between
// neighbours (no cracks). The surface keeps its shape (flat facets); normals are recomputed.
Mesh subdivide_midpoint(const Mesh& mesh);

struct ResizeReport {
  std::size_t source_triangles = 0;
  int subdivisions = 0;             // midpoint subdivisions applied
  std::size_t simplified_triangles = 0;  // what meshopt_simplify returned
  std::size_t triangles = 0;        // the final count (after the exact-count fix-up)
  float simplify_error = 0.0f;      // meshopt's relative error of the simplification
};
// A mesh with `target` triangles made from `mesh`: welded, subdivided while it has fewer,
// simplified with meshopt_simplify (no error limit) to at most `target`, then brought up to
// exactly `target` by splitting the largest triangles at their centroid (+2 each) and, for an
// odd remainder, one triangle at the midpoint of an edge (+1): a boundary edge where the
// mesh has one, else the longest edge of the largest triangle, which leaves one T-junction
// (a closed mesh always has an even count otherwise). Should meshopt_simplify stop above the
// target, the count reached is in the report and the result.
Mesh resize_to_triangle_count(const Mesh& mesh, std::size_t target, ResizeReport* report = nullptr);

// Binary little-endian PLY with positions, normals and triangles; `comment` goes into the
// header (one line) so a cache can be validated without reading the body. Atomic write.
void write_ply(const std::filesystem::path& path, const Mesh& mesh, const std::string& comment);
// The header of a PLY file: its first `comment` line (without "comment ") and face count.
// Returns false when the file is missing or not a PLY.
bool read_ply_header(const std::filesystem::path& path, std::string& comment,
                     std::size_t& faces);

// A colour and depth framebuffer of the benchmark's size (sRGB colour, 24-bit depth): frames
// are drawn here and never read back, so that a timed loop is the renderer's work alone. Needs
// a current GL context; throws RuntimeError when incomplete.
struct OffscreenTarget {
  unsigned fbo = 0, color = 0, depth = 0;
  OffscreenTarget(int width, int height);
  ~OffscreenTarget();
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;
};

// The scene `fss bench` times: `mesh` standing on the receiver, one unit tall, at the options'
// size, under one 1 x 1 rect light of o.parts parts (or the spec's), with the technique spec
// NAME[:PARTS][@FIS]. The minimal-pass program in bench/ draws the same scene.
Scene bench_scene(const BenchOptions& o, const std::filesystem::path& mesh,
                  const std::string& technique);

}  // namespace fss
