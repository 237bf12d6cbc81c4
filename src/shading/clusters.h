#pragma once
// The camera pass's clusters: an object's triangles in groups of at most 124 (meshoptimizer's
// meshlets), each with a bounding sphere and a cone that holds its triangles' normals, so
// that a frame hands the GL only the groups that can show. A closed model seen from outside
// turns about half its triangles away, and the GL would cull them only after shading their
// vertices: on llvmpipe, which transforms and sets up triangles on one thread, that is most of
// a million-triangle model's camera pass (docs/rendering.md, "Clusters").
//
// The groups culled are exactly ones the GL would draw nothing of: every triangle outside
// the view frustum, or every triangle back-facing where the GL culls back faces. So the
// picture is the same with or without them.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "fss/mesh.h"

namespace fss::shading {

struct Cluster {
  glm::vec3 center{0.0f};  // bounding sphere, object space
  float radius = 0.0f;
  glm::vec3 apex{0.0f};    // normal cone (meshopt_Bounds): apex, axis, cos(half angle)
  glm::vec3 axis{0.0f};
  float cutoff = 1.0f;     // > 1 where the normals span too much (never culled as back-facing)
  std::uint32_t first = 0;  // first index in the clustered index buffer
  std::uint32_t count = 0;  // indices (three a triangle)
};

struct ClusteredMesh {
  // The mesh's triangles in cluster order, each cluster's own triangles ordered for the
  // post-transform vertex cache; the same triangles, winding and vertices as the mesh.
  std::vector<std::uint32_t> indices;
  std::vector<Cluster> clusters;
};

// Clusters of at most 64 vertices and 124 triangles (meshopt_buildMeshlets, weighted towards
// narrow cones).
ClusteredMesh build_clusters(const Mesh& mesh);

// The ranges of one object's clustered index buffer that a frame draws, adjacent clusters
// merged into one range (one glMultiDrawElements).
struct ClusterDraw {
  std::vector<int> counts;            // indices a range (GLsizei)
  std::vector<const void*> offsets;   // byte offsets into the index buffer
  std::size_t triangles = 0;          // in all ranges
};

// The clusters that can show through `object_to_clip` (the camera's view-projection times the
// object's model matrix): those whose sphere meets the view frustum and, when `back_faces`
// (the GL culls the object's back faces), whose triangles are not all turned away from the
// eye. The eye is taken from the matrix (the point that it maps to clip space's w = 0 axis),
// so any affine model matrix works; for an orthographic camera only the frustum test runs.
void select_clusters(const std::vector<Cluster>& clusters, const glm::mat4& object_to_clip,
                     bool back_faces, ClusterDraw& out);

}  // namespace fss::shading
