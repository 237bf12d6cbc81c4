#pragma once
// Where on a plane receiver any shadow can fall: outside that region every light part is seen
// with certainty, so the receiver's pass skips the technique there (docs/rendering.md, "Lit
// without a lookup"). The region is bounded conservatively:
//   - every shadow ray starts on a part's sub-light (inside a cube around its position of 0.75
//     times the sub-light width, or of the radius of the ball that holds its cell where that
//     is more; a cone of directions that wide for a directional part) and crosses the
//     convex hull of the casters' vertices (or, with many vertices, their bounding box); a
//     central or parallel projection is projective, so the shadows of that hull from the
//     sub-lights lie in the convex hull of the projections of its points (the vertices, or the
//     box's corners) from the corners of the sub-lights' bounding boxes;
//   - the technique's filters reach a further `reach_texels` texels (measured at the farthest
//     shadowed point's depth), plus the normal offset and the bilinear footprint.
#include <vector>

#include <glm/glm.hpp>

#include "fss/scene.h"
#include "shadowmaps/shadow_maps.h"

namespace fss {

// The rectangle [lo.x, hi.x] x [lo.y, hi.y] in the receiver plane's axes (fss::light_axes of
// its normal, origin at receiver.point) outside which no shadow falls. False when there is no
// such bound (a part at or below the casters' top, a plane seen edge-on by a part, an unknown
// filter reach): then every receiver pixel runs the technique.
struct ShadowRegion {
  glm::vec3 origin{0.0f}, u{1.0f, 0.0f, 0.0f}, v{0.0f, 0.0f, 1.0f};
  glm::vec2 lo{0.0f}, hi{0.0f};
};
bool receiver_shadow_region(const Receiver& receiver, const std::vector<PartGpu>& parts,
                            const CasterBounds& casters, float reach_texels, float normal_offset,
                            ShadowRegion& region);

// The region clipped to the receiver's rectangle (its size about receiver.point; both share
// the axes and the origin): lo.x, lo.y, hi.x, hi.y, empty (hi <= lo on an axis) where they do
// not meet. What the receiver's texture cache covers and the half-resolution pass runs over.
glm::vec4 region_on_receiver(const ShadowRegion& region, const Receiver& receiver);

}  // namespace fss
