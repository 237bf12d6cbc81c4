#include "shadowmaps/shadow_region.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "fss/lights.h"

namespace fss {

bool receiver_shadow_region(const Receiver& receiver, const std::vector<PartGpu>& parts,
                            const CasterBounds& casters, float reach_texels, float normal_offset,
                            ShadowRegion& region) {
  if (parts.empty() || casters.points.empty() || !(reach_texels >= 0.0f)) return false;
  const glm::vec3 n = glm::normalize(receiver.normal);
  region.origin = receiver.point;
  light_axes(n, region.u, region.v);
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
  for (const glm::vec3& p : casters.points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  glm::vec3 box[8];
  for (int k = 0; k < 8; ++k)
    box[k] = glm::vec3(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z);
  const float plane = glm::dot(n, receiver.point);
  float top = std::numeric_limits<float>::lowest();  // the casters' highest point over the plane
  for (const glm::vec3& c : box) top = std::max(top, glm::dot(n, c) - plane);
  if (top <= 0.0f) {
    // Every caster lies on or under the plane: nothing above it to cast onto it.
    region.lo = region.hi = glm::vec2(0.0f);
    return true;
  }
  // The points whose shadows are projected: the casters' own vertices where projecting each
  // from every sub-light corner stays cheap, else the corners of their bounding box. Either
  // holds the casters in its convex hull, and a central or parallel projection maps the hull
  // of points to the hull of their shadows, so the bound holds the shadow either way; the
  // vertices' is tighter (a sphere's shadow, not its box's: analytic_overlap's region 2.07 x
  // 1.64 -> 1.71 x 1.23 m, two_objects' 2.36 x 2.15 -> 1.32 x 1.31). At most about a million
  // projections (a few ms of CPU a frame): the bench's meshes keep their box.
  constexpr std::size_t kMaxProjections = std::size_t(1) << 20;
  const bool by_vertex = casters.points.size() * parts.size() * 8 <= kMaxProjections;
  const std::span<const glm::vec3> shadowing =
      by_vertex ? std::span<const glm::vec3>(casters.points) : std::span<const glm::vec3>(box);
  glm::vec2 rlo(std::numeric_limits<float>::max()), rhi(std::numeric_limits<float>::lowest());
  float margin = 0.0f;
  auto add = [&](const glm::vec3& P, const PartGpu& part) {
    const glm::vec3 d = P - region.origin;
    const glm::vec2 q(glm::dot(d, region.u), glm::dot(d, region.v));
    rlo = glm::min(rlo, q);
    rhi = glm::max(rhi, q);
    // A texel there: per unit depth along the part's axis (perspective) or everywhere.
    const bool perspective = part.origin.w > 0.5f;
    const float depth = perspective ? std::max(glm::dot(P - glm::vec3(part.origin), glm::vec3(part.forward)), 0.0f) : 1.0f;
    margin = std::max(margin, part.params.z * depth);
  };
  for (const PartGpu& part : parts) {
    // A cube that holds the part's sub-light: 0.75 times its width holds a square cell centred
    // on the part; the ball that holds its actual cell (params.w, LightPart::sub_light_reach)
    // is wider for an elongated cell, a jittered part (up to a cell diagonal from its cell's
    // far corner) and a Disk's curved cells.
    const float half = std::max(0.75f * part.color.w, part.origin.w > 0.5f ? part.params.w : 0.0f);
    if (part.origin.w > 0.5f) {
      // A positional part: its sub-light's bounding box corners, each above every box corner.
      const glm::vec3 c(part.origin);
      for (int k = 0; k < 8; ++k) {
        const glm::vec3 L = c + half * glm::vec3(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
        const float hl = glm::dot(n, L) - plane;
        if (!(hl > top * 1.0001f)) return false;
        for (const glm::vec3& X : shadowing) {
          const float hx = glm::dot(n, X) - plane;
          add(L + (X - L) * (hl / (hl - hx)), part);
        }
      }
    } else {
      // A directional part: directions within its angular width of the travel direction.
      const glm::vec3 dir = glm::normalize(glm::vec3(part.forward));
      glm::vec3 a, b;
      light_axes(dir, a, b);
      for (int k = 0; k < 4; ++k) {
        const glm::vec3 D = dir + half * ((k & 1 ? 1.0f : -1.0f) * a + (k & 2 ? 1.0f : -1.0f) * b);
        const float down = -glm::dot(n, D);
        if (!(down > 1e-4f * glm::length(D))) return false;  // grazing or from below
        for (const glm::vec3& X : shadowing) {
          const float hx = glm::dot(n, X) - plane;
          add(X + D * (hx / down), part);
        }
      }
    }
  }
  // The filters' reach, the normal offset and the bilinear footprint, in texels at the
  // farthest shadow point's depth (the largest texel any shadowed point sees).
  margin *= reach_texels + normal_offset + 2.0f;
  region.lo = rlo - glm::vec2(margin);
  region.hi = rhi + glm::vec2(margin);
  return true;
}

glm::vec4 region_on_receiver(const ShadowRegion& region, const Receiver& receiver) {
  const glm::vec2 half = 0.5f * receiver.size;
  const glm::vec2 lo = glm::max(region.lo, -half), hi = glm::min(region.hi, half);
  return {lo, hi};
}

}  // namespace fss
