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

struct BenchOptions {
  std::filesystem::path models_dir;   // CGAL's meshes (bunny00.off, refined_elephant.off, ...)
  std::filesystem::path out_dir;      // bench.csv, bench.md and models/ (the built meshes)
  int width = 1280;                   // pixels (the paper's)
  int height = 720;                   // pixels
  int parts = 16;                     // light parts n (the paper's)
  int frames = 20;                    // timed frames per model and technique
  int warmup = 5;                     // untimed frames first
  // The paper's FSS is fuzzy@paper (its Paper FPS column); fuzzy alone is today's default.
  std::vector<std::string> techniques{"hard", "sampled", "fuzzy@paper", "fuzzy"};
  double scale_counts = 1.0;          // multiplies every triangle count (smoke tests: 0.01)
  int shadow_map_size = 1024;         // side of each part's shadow map, texels
  bool images = false;                // also write <model>-<technique>.png (one render)
  std::vector<std::string> only;      // model names to run; empty = all five
  // Row kinds: "rendered" re-renders the shadow maps every frame (the paper's frame),
  // "reused" keeps them while only the camera moves (an AR view of a still scene).
  std::vector<std::string> maps{"rendered", "reused"};
};

struct BenchRow {
  std::string model, source, technique;
  std::size_t target_triangles = 0;   // the paper's count times scale_counts
  std::size_t triangles = 0;          // the built mesh's count (what is drawn)
  int parts = 0;                      // shadow maps (n)
  std::string maps;                   // "rendered" (every frame) or "reused"
  std::size_t caster_triangles = 0;   // drawn into each part's map (shadow level of detail)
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
