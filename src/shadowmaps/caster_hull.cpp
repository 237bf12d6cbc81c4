#include "shadowmaps/caster_hull.h"

#include <cstdio>
#include <numeric>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace fss {

namespace {
std::vector<std::uint32_t> every_index(std::size_t n) {
  std::vector<std::uint32_t> all(n);
  std::iota(all.begin(), all.end(), 0u);
  return all;
}
}  // namespace

std::vector<std::uint32_t> convex_hull_vertices(std::span<const glm::vec3> points) {
  if (points.size() < 5) return every_index(points.size());
  std::vector<coordT> coords(points.size() * 3);
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) coords[3 * i + k] = points[i][k];
  // Qhull reports flat or degenerate input on its error stream: that case is handled below
  // (every point), so its messages are not the user's concern.
  std::FILE* sink = std::fopen("/dev/null", "w");
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, sink);
  char options[] = "qhull";  // the default: merged facets, whose vertices are input points
  const int exitcode = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(),
                                    False, options, nullptr, sink);
  std::vector<std::uint32_t> hull;
  if (exitcode == 0) {
    vertexT* vertex;
    FORALLvertices {
      const int id = qh_pointid(qh, vertex->point);
      if (id >= 0 && static_cast<std::size_t>(id) < points.size())
        hull.push_back(static_cast<std::uint32_t>(id));
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (sink) std::fclose(sink);
  if (exitcode != 0 || hull.size() < 4) return every_index(points.size());
  return hull;
}

}  // namespace fss
