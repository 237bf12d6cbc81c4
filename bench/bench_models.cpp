// Google Benchmark programs for the CPU side of `fss bench`: how long building a model at a
// triangle count takes (weld, midpoint subdivision, meshopt_simplify), and what refitting 16
// parts' frusta to a caster costs over every vertex or over its convex hull's
// (shadowmaps/caster_hull.h). The frame times of
// the paper's Table 1 are measured by `fss bench` itself (docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include <cmath>

#include "fss/tools/bench.h"
#include "bench/bench_models.h"
#include "fss/lights.h"
#include "fss/mesh.h"
#include "shadowmaps/caster_hull.h"
#include "shadowmaps/shadow_maps.h"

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

// A bumpy sphere of about 2 * segments^2 vertices (not convex, as a scanned model is not).
std::vector<glm::vec3> bumpy_points(int segments) {
  std::vector<glm::vec3> pts = fss::make_sphere(0.4f, segments).positions;
  for (glm::vec3& p : pts)
    p *= 1.0f + 0.3f * std::sin(17.0f * p.x) * std::sin(13.0f * p.y) * std::sin(11.0f * p.z);
  return pts;
}

// 16 parts of a 0.8 m rect light refitted to the casters: what moving an object costs.
void fit_sixteen(benchmark::State& state, bool hull) {
  std::vector<glm::vec3> pts = bumpy_points(static_cast<int>(state.range(0)));
  if (hull) {
    std::vector<glm::vec3> kept;
    for (std::uint32_t i : fss::convex_hull_vertices(pts)) kept.push_back(pts[i]);
    pts = std::move(kept);
  }
  fss::CasterBounds b{glm::vec3(0.0f), 0.0f, pts};
  const std::vector<glm::vec3>* sets[1] = {&b.points};
  fss::bounding_sphere(sets, b.center, b.radius);
  fss::Light light;
  light.type = fss::Light::Type::Rect;
  light.center = {-1.2f, 2.5f, 0.8f};
  light.normal = -light.center;
  const std::vector<fss::LightPart> parts = fss::split_light(light, 16);
  for (auto _ : state)
    for (const fss::LightPart& p : parts) benchmark::DoNotOptimize(fss::fit_part(p, b, 1024));
  state.counters["points"] = static_cast<double>(pts.size());
}
void BM_FitPartsEveryVertex(benchmark::State& state) { fit_sixteen(state, false); }
void BM_FitPartsHullVertices(benchmark::State& state) { fit_sixteen(state, true); }
BENCHMARK(BM_FitPartsEveryVertex)->Arg(128)->Arg(512)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitPartsHullVertices)->Arg(128)->Arg(512)->Unit(benchmark::kMillisecond);

// Qhull on the same points, once per caster when the renderer is made.
void BM_ConvexHull(benchmark::State& state) {
  const std::vector<glm::vec3> pts = bumpy_points(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(fss::convex_hull_vertices(pts));
  state.counters["points"] = static_cast<double>(pts.size());
}
BENCHMARK(BM_ConvexHull)->Arg(128)->Arg(512)->Unit(benchmark::kMillisecond);

}  // namespace
