#pragma once
// Triangle meshes: loading through Assimp and the built-in primitives.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "fss/image.h"

namespace fss {

struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;      // one per position, unit length
  std::vector<std::uint32_t> indices;  // three per triangle, counter-clockwise = front
  // Texture coordinates, empty or one per position: u to the image's right, v up from its
  // bottom row (Assimp's and OpenGL's convention; glTF's top-left origin is flipped on load).
  std::vector<glm::vec2> uvs;

  std::size_t triangle_count() const { return indices.size() / 3; }
  // Axis-aligned bounds; both zero for an empty mesh.
  glm::vec3 min_corner() const;
  glm::vec3 max_corner() const;
  // Applies an affine transform (normals by the inverse transpose).
  void transform(const glm::mat4& m);
};

// Area-weighted vertex normals from the triangles (the cross product's length is twice the
// area); `fallback` where no triangle with an area touches a vertex. The one vertex-normal
// computation of fss: the loader's repair, the depth receiver and the benchmark models use it.
std::vector<glm::vec3> area_weighted_normals(const Mesh& mesh,
                                             const glm::vec3& fallback = {0.0f, 1.0f, 0.0f});
// mesh.normals = area_weighted_normals(mesh).
void compute_vertex_normals(Mesh& mesh);

// Merges vertices at identical positions (meshoptimizer's remap), dropping the seams a file
// has at normal or texture-coordinate breaks, so that simplification and subdivision see one
// connected surface; triangles that collapse onto an edge are dropped. The result has no uvs;
// its normals are recomputed (area-weighted) when `normals`, else left empty.
Mesh weld_positions(const Mesh& mesh, bool normals = true);
// Whether a mesh encloses a volume, and which way its front faces look: Open unless, welded
// by position, every edge is run as often in one direction as in the other by the triangles
// that join there (two, or four where two sheets touch); then Outward or Inward by the sign of
// the enclosed volume. A closed mesh never shows its
// back faces, so the renderer culls them.
enum class Closure { Open, Outward, Inward };
Closure mesh_closure(const Mesh& mesh);
// The sphere around every point of `sets` that the shadow casters are bounded by (the parts'
// frusta, the reference's scale): centred on their bounding box, reaching the farthest point.
// Centre 0 and radius 0 when there are no points.
void bounding_sphere(std::span<const std::vector<glm::vec3>* const> sets, glm::vec3& center,
                     float& radius);
// Drops vertices that no triangle uses and renumbers the rest in first-use order; clears the
// normals and uvs (the caller recomputes what it needs).
void drop_unused_vertices(Mesh& mesh);

// The base colour of a part of a model (glTF 2.0 pbrMetallicRoughness, section 3.9.2: the
// albedo is baseColorFactor times the sRGB-decoded baseColorTexture; other formats: the
// diffuse colour and diffuse texture). Alpha, metallic and roughness are not used.
struct Material {
  glm::vec3 base_color{1.0f};            // linear RGB factor
  std::shared_ptr<const Image> texture;  // sRGB RGB8, top row first; null = none
  // False for the importer's stand-in where the file assigns no material (Assimp's
  // DefaultMaterial, the glTF default material): the scene's colour applies then.
  bool from_file = false;
};

// A model as the file has it: one part per material, each with its own mesh (positions,
// normals and, when the file has them, texture coordinates of channel 0).
struct ModelPart {
  Mesh mesh;
  Material material;
};
struct Model {
  std::vector<ModelPart> parts;
};

// Loads OBJ, PLY, OFF, STL, glTF/GLB (anything Assimp reads), triangulated. Normals the file
// has are kept as written; where it has none they are generated smooth across edges whose
// faces meet at less than 80 degrees and split (faceted) at sharper ones, so a box stays a
// box and a scanned model stays smooth (positions within 1e-6 of the model's size count as one
// for this). Vertices are welded only where position, normal and
// texture coordinates all agree. Base colour textures are read from files beside the model or
// from the file itself (glTF data URIs, GLB buffers). Throws InputError naming the file when
// it is missing, unreadable, has no triangles, or a texture cannot be read.
Model load_model(const std::filesystem::path& file);
// load_model with all parts merged into one mesh and the materials dropped.
Mesh load_mesh(const std::filesystem::path& file);

// UV sphere around the origin; `segments` around the equator and segments/2 rings.
Mesh make_sphere(float radius, int segments = 64);
// Axis-aligned box centred on the origin with the given edge lengths.
Mesh make_box(const glm::vec3& size);
// Square in the xz plane, centred on the origin, facing +y.
Mesh make_plane(float width, float depth);

}  // namespace fss
