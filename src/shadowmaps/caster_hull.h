#pragma once
// The vertices of a caster's convex hull (Qhull): the only points that the parts' frusta, the
// casters' bounding sphere and the receiver's shadow region depend on. Each of those is an
// extreme of the points, a maximum of a linear function (bounding box, nearest depth), of a
// linear-fractional one (a central projection's bounds) or of a convex one (distance from a
// centre), and every such maximum over a point set is reached at a vertex of its hull. So
// the hull's vertices give the same frusta as all the points, at a fraction of the work: the
// bench's Boboboy keeps 7,195 of its 628,874 vertices, the Elephant 1,042 of 19,641
// (docs/rendering.md, "The casters' convex hull").
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

namespace fss {

// Indices into `points` of the vertices of their convex hull. Where the points span no volume
// (fewer than 4, all on one plane or line) or Qhull fails, every index: never fewer points
// than the extremes need.
std::vector<std::uint32_t> convex_hull_vertices(std::span<const glm::vec3> points);

}  // namespace fss
