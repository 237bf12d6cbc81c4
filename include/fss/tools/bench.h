#pragma once
// `fss bench`: the paper's Table 1 (frames per second of the fuzzy soft shadows for models of
// 39,290 to 1,257,756 triangles at 1280x720 with 16 light parts), reproduced on whatever GL
// the machine has, with the hard and sampled techniques beside the fuzzy one.
//
// The paper's models (Elephant, Bunny, Lucy, Dog, Boboboy) are not all available, so each is
// built from one of CGAL's meshes at the paper's triangle count: midpoint subdivision (1 -> 4
// triangles) until the mesh has at least that many, then meshoptimizer's edge-collapse
// simplification down to it. The count reached is recorded, exact or not.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "fss/mesh.h"

namespace fss {

// One row of the paper's Table 1 and the CGAL mesh that stands in for the paper's model.
struct BenchModelSpec {
  std::string name;            // the paper's name ("Elephant")
  std::string source;          // file in the models folder ("refined_elephant.off")
  std::size_t triangles = 0;   // the paper's triangle count
  double paper_fps = 0.0;      // the paper's FPS (i7-4790, GTX 960)
};
// The five rows of Table 1, in the paper's order.
const std::vector<BenchModelSpec>& paper_models();

// Merges vertices at identical positions (meshoptimizer's remap), dropping normals' seams,
// so that subdivision and simplification see a connected surface. Normals are recomputed.
Mesh weld_positions(const Mesh& mesh);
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

struct BenchOptions {
  std::filesystem::path models_dir;   // CGAL's meshes (bunny00.off, refined_elephant.off, ...)
  std::filesystem::path out_dir;      // bench.csv, bench.md and models/ (the built meshes)
  int width = 1280;                   // pixels (the paper's)
  int height = 720;                   // pixels
  int parts = 16;                     // light parts n (the paper's)
  int frames = 20;                    // timed frames per model and technique
  int warmup = 5;                     // untimed frames first
  std::vector<std::string> techniques{"hard", "sampled", "fuzzy"};
  double scale_counts = 1.0;          // multiplies every triangle count (smoke tests: 0.01)
  int shadow_map_size = 1024;         // side of each part's shadow map, texels
  bool images = false;                // also write <model>-<technique>.png (one render)
  std::vector<std::string> only;      // model names to run; empty = all five
};

struct BenchRow {
  std::string model, source, technique;
  std::size_t target_triangles = 0;   // the paper's count times scale_counts
  std::size_t triangles = 0;          // the built mesh's count (what is drawn)
  int parts = 0;                      // shadow maps rendered per frame
  int frames = 0;
  double frame_ms = 0.0;              // median wall time of draw + glFinish, ms
  double fps = 0.0;                   // 1000 / frame_ms
  double gpu_ms = 0.0;                // median of shadow + main from timer queries, ms
  double shadow_ms = 0.0;             // median GPU shadow-map pass, ms
  double main_ms = 0.0;               // median GPU main pass, ms
  double frame_ms_min = 0.0, frame_ms_max = 0.0;
  double paper_fps = 0.0;             // the paper's (fuzzy, GTX 960)
};

struct BenchReport {
  std::string gl_renderer, cpu, date, command;
  BenchOptions options;
  std::vector<BenchRow> rows;
};

// Progress: `done` of `total` frames, and what is being done.
using BenchProgress = std::function<void(int done, int total, const std::string& what)>;

// Builds (or reads from out_dir/models/) the models and times every model x technique.
// Needs a current GL 4.5 context. Throws InputError for a missing mesh or bad option.
BenchReport run_bench(const BenchOptions& options, const BenchProgress& progress = {});

std::string bench_csv(const BenchReport& report);
std::string bench_markdown(const BenchReport& report);
// A fixed-width table for the terminal.
std::string bench_table(const BenchReport& report);
// "AMD EPYC 7B13 (2 threads)" from /proc/cpuinfo; "unknown CPU" when it cannot be read.
std::string cpu_description();

}  // namespace fss
