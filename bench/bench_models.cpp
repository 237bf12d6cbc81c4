// Google Benchmark programs for the CPU side of `fss bench`: how long building a model at a
// triangle count takes (weld, midpoint subdivision, meshopt_simplify). The frame times of
// the paper's Table 1 are measured by `fss bench` itself (docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include "fss/tools/bench.h"
#include "bench/bench_models.h"
#include "fss/mesh.h"

namespace {

void BM_SubdivideMidpoint(benchmark::State& state) {
  const fss::Mesh sphere = fss::weld_positions(fss::make_sphere(1.0f, static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(fss::subdivide_midpoint(sphere));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sphere.triangle_count()));
}
BENCHMARK(BM_SubdivideMidpoint)->Arg(64)->Arg(256)->Unit(benchmark::kMillisecond);

void BM_ResizeToHalf(benchmark::State& state) {
  const fss::Mesh sphere = fss::make_sphere(1.0f, static_cast<int>(state.range(0)));
  const std::size_t target = sphere.triangle_count() / 2;
  for (auto _ : state) benchmark::DoNotOptimize(fss::resize_to_triangle_count(sphere, target));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(sphere.triangle_count()));
}
BENCHMARK(BM_ResizeToHalf)->Arg(64)->Arg(256)->Unit(benchmark::kMillisecond);

}  // namespace
