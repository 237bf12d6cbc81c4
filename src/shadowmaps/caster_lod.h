#pragma once
// Shadow casters at the maps' resolution: each caster is simplified (meshoptimizer's edge
// collapse) until its surface would move by more than a fraction of the finest shadow-map
// texel it lands in. A 1024^2 map cannot tell a million triangles from a few tens of
// thousands, so the shadow pass stops growing with the model; the camera still draws the full
// mesh. docs/rendering.md, "Shadow level of detail", says why the bound is invisible.
#include <cstddef>
#include <memory>
#include <vector>

#include "fss/mesh.h"
#include "shadowmaps/shadow_maps.h"

namespace fss {

// Below this many triangles a caster is drawn as it is: the pass is dominated by fill, and
// simplifying would save nothing measurable.
inline constexpr std::size_t kMinLodTriangles = 4096;

struct CasterLod {
  Mesh mesh;                         // positions and triangles only (all the pass reads);
                                     // empty when not reduced
  std::size_t source_triangles = 0;
  float tolerance = 0.0f;            // the world-space bound it was made for
  float error = 0.0f;                // meshoptimizer's estimate of the deviation, world units
  bool reduced = false;              // false: draw the source itself
};

// The deviation a caster may have from its true surface, world units: `texels` times the
// smallest texel footprint any part's map has over the casters. A perspective part's frustum
// is fitted around the casters' bounding sphere, so its finest texels are at the near plane
// (params.x) where they measure params.z per unit depth; an orthographic part's texels are
// params.z everywhere. Zero when `texels` is zero (LOD off).
float caster_tolerance(const std::vector<PartGpu>& parts, float texels);

// `caster` welded by position and simplified by meshopt_simplify until the next collapse would
// exceed `tolerance` (meshoptimizer measures its error relative to the mesh's extent,
// meshopt_simplifyScale). Casters under kMinLodTriangles, and reductions that keep more than
// 90% of the triangles, are left to the source (reduced = false, mesh empty).
CasterLod make_caster_lod(const Mesh& caster, float tolerance);

// make_caster_lod through a process-wide cache keyed by the mesh's contents and the tolerance
// rounded down to a step of 2^(1/4), so that renderers of the same model share one LOD and a
// light that moves a little does not redo it. Rounding down keeps the bound. Thread-safe;
// least recently used entries go beyond 512 MiB.
std::shared_ptr<const CasterLod> cached_caster_lod(const Mesh& caster, float tolerance);

}  // namespace fss
