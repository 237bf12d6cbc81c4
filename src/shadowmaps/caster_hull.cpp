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
  // "Qc": the points within roundoff of a facet are kept with it (coplanar points), not
  // dropped as inside. One of them may be an extreme by less than that roundoff; taking them
  // as well makes every extreme exactly the one over all the points.
  char options[] = "qhull Qc";
  const int exitcode = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(),
                                    False, options, nullptr, sink);
  std::vector<std::uint32_t> hull;
  if (exitcode == 0) {
    auto keep = [&](pointT* point) {
      const int id = qh_pointid(qh, point);
      if (id >= 0 && static_cast<std::size_t>(id) < points.size())
        hull.push_back(static_cast<std::uint32_t>(id));
    };
    vertexT* vertex;
    FORALLvertices keep(vertex->point);
    facetT* facet;
    pointT *point, **pointp;
    FORALLfacets FOREACHpoint_(facet->coplanarset) keep(point);
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (sink) std::fclose(sink);
  if (exitcode != 0 || hull.size() < 4) return every_index(points.size());
  return hull;
}

}  // namespace fss
