#include "shadowmaps/caster_lod.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <list>
#include <mutex>
#include <string_view>

#include <meshoptimizer.h>

namespace fss {

float caster_tolerance(const std::vector<PartGpu>& parts, float texels) {
  if (texels <= 0.0f || parts.empty()) return 0.0f;
  float finest = std::numeric_limits<float>::max();
  for (const PartGpu& p : parts) {
    const bool perspective = p.origin.w > 0.5f;
    finest = std::min(finest, perspective ? p.params.z * p.params.x : p.params.z);
  }
  return texels * finest;
}

CasterLod make_caster_lod(const Mesh& caster, float tolerance) {
  CasterLod lod;
  lod.source_triangles = caster.triangle_count();
  lod.tolerance = tolerance;
  if (tolerance <= 0.0f || lod.source_triangles < kMinLodTriangles) return lod;
  lod.mesh = weld_positions(caster, false);
  const Mesh& m = lod.mesh;
  const float scale = meshopt_simplifyScale(&m.positions[0].x, m.positions.size(), sizeof(glm::vec3));
  if (!(scale > 0.0f)) {
    lod.mesh = Mesh{};
    return lod;
  }
  std::vector<std::uint32_t> dst(m.indices.size());
  float relative = 0.0f;
  // Target count 0: only the error bound stops the collapses.
  const std::size_t n =
      meshopt_simplify(dst.data(), m.indices.data(), m.indices.size(), &m.positions[0].x,
                       m.positions.size(), sizeof(glm::vec3), 0, tolerance / scale, 0, &relative);
  if (n == 0 || n / 3 > lod.source_triangles * 9 / 10) {
    lod.mesh = Mesh{};
    return lod;
  }
  dst.resize(n);
  lod.mesh.indices = std::move(dst);
  drop_unused_vertices(lod.mesh);
  lod.error = relative * scale;
  lod.reduced = true;
  return lod;
}

namespace {

struct CacheEntry {
  std::uint64_t hash;
  std::size_t count;  // positions and indices, to make a hash collision harmless in practice
  int level;
  std::shared_ptr<const CasterLod> lod;
  std::size_t bytes;
};

std::uint64_t mesh_hash(const Mesh& m) {
  const std::hash<std::string_view> h;
  const auto p = h(std::string_view(reinterpret_cast<const char*>(m.positions.data()),
                                    m.positions.size() * sizeof(glm::vec3)));
  const auto i = h(std::string_view(reinterpret_cast<const char*>(m.indices.data()),
                                    m.indices.size() * sizeof(std::uint32_t)));
  return p ^ (i + 0x9e3779b97f4a7c15ull + (p << 6) + (p >> 2));
}

constexpr std::size_t kCacheBytes = std::size_t{512} << 20;

}  // namespace

std::shared_ptr<const CasterLod> cached_caster_lod(const Mesh& caster, float tolerance) {
  static std::mutex mutex;
  static std::list<CacheEntry> entries;  // most recently used first
  static std::size_t total = 0;
  // Level k stands for the tolerance 2^(k/4): the largest step not above the one asked for.
  const int level = tolerance > 0.0f ? static_cast<int>(std::floor(4.0f * std::log2(tolerance)))
                                     : std::numeric_limits<int>::min();
  const float rounded = tolerance > 0.0f ? std::exp2(static_cast<float>(level) / 4.0f) : 0.0f;
  const std::uint64_t hash = mesh_hash(caster);
  const std::size_t count = caster.positions.size() + caster.indices.size();
  std::lock_guard lock(mutex);
  for (auto it = entries.begin(); it != entries.end(); ++it)
    if (it->hash == hash && it->count == count && it->level == level) {
      entries.splice(entries.begin(), entries, it);
      return it->lod;
    }
  auto lod = std::make_shared<const CasterLod>(make_caster_lod(caster, rounded));
  const std::size_t bytes = lod->mesh.positions.size() * sizeof(glm::vec3) +
                            lod->mesh.indices.size() * sizeof(std::uint32_t);
  entries.push_front({hash, count, level, lod, bytes});
  total += bytes;
  while (total > kCacheBytes && entries.size() > 1) {
    total -= entries.back().bytes;
    entries.pop_back();
  }
  return lod;
}

}  // namespace fss
