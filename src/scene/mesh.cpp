// Triangle meshes: Assimp loading and the built-in primitives.
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <string_view>
#include <tuple>

#include <assimp/Importer.hpp>
#include <assimp/commonMetaData.h>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_inverse.hpp>

#include "fss/error.h"
#include "fss/io.h"
#include "fss/mesh.h"
#include "scene/mesh_check.h"

namespace fss {

glm::vec3 Mesh::min_corner() const {
  if (positions.empty()) return glm::vec3(0.0f);
  glm::vec3 lo(std::numeric_limits<float>::max());
  for (const auto& p : positions) lo = glm::min(lo, p);
  return lo;
}

glm::vec3 Mesh::max_corner() const {
  if (positions.empty()) return glm::vec3(0.0f);
  glm::vec3 hi(std::numeric_limits<float>::lowest());
  for (const auto& p : positions) hi = glm::max(hi, p);
  return hi;
}

void Mesh::transform(const glm::mat4& m) {
  const glm::mat3 normal_matrix = glm::inverseTranspose(glm::mat3(m));
  for (auto& p : positions) p = glm::vec3(m * glm::vec4(p, 1.0f));
  for (auto& n : normals) {
    glm::vec3 t = normal_matrix * n;
    float len = glm::length(t);
    if (len > 0.0f) n = t / len;
  }
  // A mirroring transform turns counter-clockwise triangles clockwise; swap two corners so
  // that counter-clockwise stays the front.
  if (glm::determinant(glm::mat3(m)) < 0.0f) {
    for (std::size_t i = 0; i + 2 < indices.size(); i += 3) std::swap(indices[i + 1], indices[i + 2]);
  }
}

std::vector<glm::vec3> area_weighted_normals(const Mesh& mesh, const glm::vec3& fallback) {
  std::vector<glm::vec3> n(mesh.positions.size(), glm::vec3(0.0f));
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const auto a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
    // The cross product's length is twice the area: area weighting for free.
    const glm::vec3 f = glm::cross(mesh.positions[b] - mesh.positions[a],
                                   mesh.positions[c] - mesh.positions[a]);
    n[a] += f;
    n[b] += f;
    n[c] += f;
  }
  for (auto& v : n) {
    const float len = glm::length(v);
    v = len > 0.0f && std::isfinite(len) ? v / len : fallback;
  }
  return n;
}

void compute_vertex_normals(Mesh& mesh) { mesh.normals = area_weighted_normals(mesh); }

namespace {

// Faces meeting at less than this angle are shaded smooth across their shared vertices; at
// more, the vertex is split and each side keeps its own normal. A box (90 degrees) stays
// faceted, a scanned or subdivided surface (a few degrees between neighbours) smooth.
constexpr float kCreaseAngleDeg = 80.0f;

// Normals the file has but that are unusable (zero or not finite, as Assimp leaves them for
// degenerate triangles) are replaced by area-weighted ones; usable ones are only normalised.
void repair_normals(Mesh& mesh) {
  bool bad = mesh.normals.size() != mesh.positions.size();
  for (std::size_t i = 0; !bad && i < mesh.normals.size(); ++i) {
    float len = glm::length(mesh.normals[i]);
    bad = !std::isfinite(len) || std::abs(len - 1.0f) > 1e-3f;
  }
  if (!bad) return;
  const std::vector<glm::vec3> from_faces = area_weighted_normals(mesh);
  mesh.normals.resize(mesh.positions.size(), glm::vec3(0.0f));
  for (std::size_t i = 0; i < mesh.normals.size(); ++i) {
    glm::vec3& n = mesh.normals[i];
    float len = glm::length(n);
    n = std::isfinite(len) && len > 1e-12f ? n / len : from_faces[i];
  }
}

// Normals for a mesh the file gives none: area-weighted over the faces around each position
// whose normals lie within `crease_deg` of each other (grouped transitively), so a vertex on
// a crease is split into one vertex per side. Vertices at one position are treated as one
// (a texture seam does not become a shading seam); texture coordinates are kept per vertex.
void generate_normals(Mesh& mesh, float crease_deg) {
  const std::size_t corners = mesh.indices.size() - mesh.indices.size() % 3;
  std::vector<glm::vec3> face(corners / 3);
  for (std::size_t t = 0; t < face.size(); ++t) {
    const glm::vec3& a = mesh.positions[mesh.indices[3 * t]];
    glm::vec3 n = glm::cross(mesh.positions[mesh.indices[3 * t + 1]] - a,
                             mesh.positions[mesh.indices[3 * t + 2]] - a);
    const float len = glm::length(n);
    face[t] = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f);
  }
  // The corners at each position. Positions are compared on a grid of 1e-6 of the mesh's
  // extent: a seam written with rounding (a sphere's sin(2 pi) != 0) is still one position.
  // In double and from the lowest corner, so the cell index stays within about 2e6 whatever
  // the coordinates (near float's limit the float extent overflowed and the index did not fit
  // a long long: undefined behaviour, found by fuzz/fuzz_mesh.cpp).
  const glm::dvec3 lo(mesh.min_corner()), hi(mesh.max_corner());
  const double cell = std::max(1e-6 * glm::length(hi - lo), std::numeric_limits<double>::min());
  std::map<std::tuple<long long, long long, long long>, std::uint32_t> position_id;
  std::vector<std::uint32_t> corner_position(corners);
  for (std::size_t c = 0; c < corners; ++c) {
    const glm::dvec3 q = glm::round((glm::dvec3(mesh.positions[mesh.indices[c]]) - lo) / cell);
    corner_position[c] =
        position_id
            .try_emplace({static_cast<long long>(q.x), static_cast<long long>(q.y),
                          static_cast<long long>(q.z)},
                         static_cast<std::uint32_t>(position_id.size()))
            .first->second;
  }
  std::vector<std::vector<std::uint32_t>> at_position(position_id.size());
  for (std::size_t c = 0; c < corners; ++c)
    at_position[corner_position[c]].push_back(static_cast<std::uint32_t>(c));
  // Per position, union-find over its corners: two join when their faces' normals are within
  // the crease angle. A degenerate face (no normal) stays alone and gets the fallback.
  const float cos_limit = std::cos(glm::radians(crease_deg));
  std::vector<std::uint32_t> group(corners);
  std::iota(group.begin(), group.end(), 0u);
  auto root = [&](std::uint32_t c) {
    while (group[c] != c) c = group[c] = group[group[c]];
    return c;
  };
  for (const auto& cs : at_position)
    for (std::size_t i = 0; i < cs.size(); ++i)
      for (std::size_t j = i + 1; j < cs.size(); ++j) {
        const glm::vec3 &fi = face[cs[i] / 3], &fj = face[cs[j] / 3];
        if (fi == glm::vec3(0.0f) || fj == glm::vec3(0.0f)) continue;
        // The tolerance lets a zero crease angle still join coplanar faces.
        if (glm::dot(fi, fj) >= cos_limit - 1e-6f) group[root(cs[i])] = root(cs[j]);
      }
  // One smoothing vertex per group: area_weighted_normals over the mesh re-indexed by group.
  Mesh smoothing;
  smoothing.indices.resize(corners);
  std::map<std::uint32_t, std::uint32_t> group_vertex;
  for (std::size_t c = 0; c < corners; ++c) {
    auto [it, fresh] =
        group_vertex.try_emplace(root(static_cast<std::uint32_t>(c)),
                                 static_cast<std::uint32_t>(smoothing.positions.size()));
    if (fresh) smoothing.positions.push_back(mesh.positions[mesh.indices[c]]);
    smoothing.indices[c] = it->second;
  }
  const std::vector<glm::vec3> normals = area_weighted_normals(smoothing);
  // Output vertex per (input vertex, smoothing vertex): split only where a crease runs.
  Mesh out;
  out.indices.resize(corners);
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> vertex;
  const bool uvs = mesh.uvs.size() == mesh.positions.size();
  for (std::size_t c = 0; c < corners; ++c) {
    const std::uint32_t v = mesh.indices[c];
    auto [it, fresh] = vertex.try_emplace({v, smoothing.indices[c]},
                                          static_cast<std::uint32_t>(out.positions.size()));
    if (fresh) {
      out.positions.push_back(mesh.positions[v]);
      out.normals.push_back(normals[smoothing.indices[c]]);
      if (uvs) out.uvs.push_back(mesh.uvs[v]);
    }
    out.indices[c] = it->second;
  }
  mesh = std::move(out);
}

// Appends `src` to `dst`; texture coordinates become zero where only one of them has any.
void append(Mesh& dst, const Mesh& src) {
  const auto base = static_cast<std::uint32_t>(dst.positions.size());
  const bool uvs = !src.uvs.empty() || !dst.uvs.empty();
  dst.positions.insert(dst.positions.end(), src.positions.begin(), src.positions.end());
  dst.normals.insert(dst.normals.end(), src.normals.begin(), src.normals.end());
  if (uvs) {
    dst.uvs.resize(base, glm::vec2(0.0f));
    dst.uvs.insert(dst.uvs.end(), src.uvs.begin(), src.uvs.end());
    dst.uvs.resize(dst.positions.size(), glm::vec2(0.0f));
  }
  for (auto i : src.indices) dst.indices.push_back(base + i);
}

bool is_gltf2(const aiScene* scene) {
  aiString format;
  return scene->mMetaData && scene->mMetaData->Get(AI_METADATA_SOURCE_FORMAT, format) &&
         std::string_view(format.C_Str()).starts_with("glTF2");
}

// A base colour texture: embedded in the file (glTF data URIs and GLB buffers arrive as "*N"
// or by name through GetEmbeddedTexture) or a file relative to the model's folder.
std::shared_ptr<const Image> read_texture(const aiScene* scene, const std::string& ref,
                                          const std::filesystem::path& model,
                                          const std::string& material) {
  const std::string what =
      fmt::format("{}: material {}: base colour texture {}", model.string(), material, ref);
  if (const aiTexture* t = scene->GetEmbeddedTexture(ref.c_str())) {
    // mHeight == 0: mWidth bytes of a compressed file (PNG, JPEG); otherwise raw BGRA texels.
    if (t->mHeight == 0) return std::make_shared<const Image>(decode_rgb_image(t->pcData, t->mWidth, what));
    Image img{static_cast<int>(t->mWidth), static_cast<int>(t->mHeight), 3, {}};
    img.pixels.reserve(static_cast<std::size_t>(t->mWidth) * t->mHeight * 3);
    for (std::size_t i = 0; i < static_cast<std::size_t>(t->mWidth) * t->mHeight; ++i)
      img.pixels.insert(img.pixels.end(), {t->pcData[i].r, t->pcData[i].g, t->pcData[i].b});
    return std::make_shared<const Image>(std::move(img));
  }
  const std::filesystem::path file = model.parent_path() / std::filesystem::path(ref);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(fmt::format("{}: {} not found (expected a PNG or JPEG image)", what, file.string()));
  const std::string bytes = read_text_file(file);
  return std::make_shared<const Image>(decode_rgb_image(bytes.data(), bytes.size(), what));
}

Material read_material(const aiScene* scene, unsigned index, const std::filesystem::path& model,
                       std::map<std::string, std::shared_ptr<const Image>>& textures) {
  Material out;
  if (index >= scene->mNumMaterials) return out;
  const aiMaterial* m = scene->mMaterials[index];
  aiString name;
  m->Get(AI_MATKEY_NAME, name);
  // Assimp adds a stand-in where the file assigns no material: named DefaultMaterial (OBJ,
  // STL) or unnamed (OFF, PLY); the glTF 2.0 importer appends the spec's default material as
  // the last one.
  out.from_file = is_gltf2(scene) ? index + 1 < scene->mNumMaterials
                                  : name.length > 0 && name != aiString(AI_DEFAULT_MATERIAL_NAME);
  if (!out.from_file) return out;
  // glTF's baseColorFactor is linear (glTF 2.0, 3.9.2); an OBJ's Kd is taken as linear too.
  aiColor4D c;
  if (m->Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS || m->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS)
    out.base_color = glm::vec3(c.r, c.g, c.b);
  aiString ref;
  if (m->GetTexture(aiTextureType_BASE_COLOR, 0, &ref) == AI_SUCCESS ||
      m->GetTexture(aiTextureType_DIFFUSE, 0, &ref) == AI_SUCCESS) {
    auto it = textures.find(ref.C_Str());
    if (it == textures.end())
      it = textures
               .emplace(ref.C_Str(),
                        read_texture(scene, ref.C_Str(), model,
                                     name.length ? fmt::format("'{}'", name.C_Str())
                                                 : fmt::format("{}", index)))
               .first;
    out.texture = it->second;
  }
  return out;
}

}  // namespace

Model load_model(const std::filesystem::path& file) {
  check_mesh_file(file);  // what Assimp's OFF and PLY readers let through
  Assimp::Importer importer;
  // Points and lines are of no use to a shadow caster: SortByPType drops them.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // No aiProcess_GenSmoothNormals: on indexed input (glTF, PLY) it gives each vertex the normal
  // of its last face; generate_normals does it. JoinIdenticalVertices welds only vertices
  // whose every attribute (position, normal, texture coordinates) is equal.
  // ValidateDataStructure runs before the other steps (Assimp's post-processing order) and
  // refuses a scene whose faces index missing vertices, which the later steps would read out
  // of bounds.
  const unsigned flags = aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                         aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
                         aiProcess_SortByPType;
  const aiScene* scene = importer.ReadFile(file.string(), flags);
  if (!scene)
    throw InputError(fmt::format("{}: cannot read mesh: {}", file.string(), importer.GetErrorString()));
  // glTF 2.0 (3.7.2.1): "When normals are not specified, client implementations MUST
  // calculate flat normals"; other formats get the crease-angle smoothing.
  const float crease_deg = is_gltf2(scene) ? 0.0f : kCreaseAngleDeg;

  Model model;
  std::map<unsigned, std::size_t> part_of_material;
  std::map<std::string, std::shared_ptr<const Image>> textures;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* in = scene->mMeshes[mi];
    if (!(in->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    Mesh mesh;
    for (unsigned v = 0; v < in->mNumVertices; ++v) {
      const aiVector3D& p = in->mVertices[v];
      mesh.positions.emplace_back(p.x, p.y, p.z);
      if (in->mNormals) mesh.normals.emplace_back(in->mNormals[v].x, in->mNormals[v].y, in->mNormals[v].z);
      if (in->HasTextureCoords(0))
        mesh.uvs.emplace_back(in->mTextureCoords[0][v].x, in->mTextureCoords[0][v].y);
    }
    for (unsigned f = 0; f < in->mNumFaces; ++f) {
      const aiFace& face = in->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (int k = 0; k < 3; ++k) mesh.indices.push_back(face.mIndices[k]);
    }
    if (mesh.indices.empty()) continue;
    for (const auto& p : mesh.positions) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw InputError(
            fmt::format("{}: cannot read mesh: a vertex position is not finite", file.string()));
    }
    if (in->mNormals)
      repair_normals(mesh);
    else
      generate_normals(mesh, crease_deg);
    auto [it, fresh] = part_of_material.try_emplace(in->mMaterialIndex, model.parts.size());
    if (fresh) model.parts.push_back({{}, read_material(scene, in->mMaterialIndex, file, textures)});
    append(model.parts[it->second].mesh, mesh);
  }
  if (model.parts.empty())
    throw InputError(fmt::format("{}: cannot read mesh: no triangles in the file", file.string()));
  // A texture needs coordinates to be looked up with; without them the factor alone applies.
  for (auto& part : model.parts)
    if (part.mesh.uvs.empty()) part.material.texture.reset();
  return model;
}

Mesh load_mesh(const std::filesystem::path& file) {
  Mesh merged;
  for (const auto& part : load_model(file).parts) append(merged, part.mesh);
  return merged;
}

Mesh make_sphere(float radius, int segments) {
  segments = std::max(segments, 3);
  const int rings = std::max(segments / 2, 2);
  Mesh mesh;
  // Vertex (i, j): ring i from the north pole (theta = 0) to the south pole (theta = pi),
  // column j around the y axis; the seam column is duplicated so every column has its own.
  for (int i = 0; i <= rings; ++i) {
    const float theta = glm::pi<float>() * static_cast<float>(i) / static_cast<float>(rings);
    for (int j = 0; j <= segments; ++j) {
      // The seam column is column 0 again to the bit (sin and cos of a float 2 pi are not 0 and
      // 1), so that welding by position closes the sphere and the renderer culls its back.
      const float phi = j == segments ? 0.0f
                                      : glm::two_pi<float>() * static_cast<float>(j) / static_cast<float>(segments);
      glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      if (i == 0 || i == rings) n = glm::vec3(0.0f, i == 0 ? 1.0f : -1.0f, 0.0f);
      mesh.positions.push_back(radius * n);
      mesh.normals.push_back(n);
    }
  }
  auto vertex = [&](int i, int j) { return static_cast<std::uint32_t>(i * (segments + 1) + j); };
  // With phi growing along j and theta along i, cross(d/dphi, d/dtheta) points outward, so
  // (i,j), (i,j+1), (i+1,j) is counter-clockwise seen from outside. The pole rings get one
  // triangle per column instead of a degenerate quad.
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      if (i != 0) mesh.indices.insert(mesh.indices.end(), {vertex(i, j), vertex(i, j + 1), vertex(i + 1, j)});
      if (i != rings - 1)
        mesh.indices.insert(mesh.indices.end(), {vertex(i, j + 1), vertex(i + 1, j + 1), vertex(i + 1, j)});
    }
  }
  return mesh;
}

Mesh make_box(const glm::vec3& size) {
  const glm::vec3 h = 0.5f * size;
  Mesh mesh;
  // Each face: outward normal n and in-plane axes u, v with cross(u, v) = n, so corners taken
  // in the order (-u-v), (+u-v), (+u+v), (-u+v) run counter-clockwise seen from outside.
  struct Face {
    glm::vec3 n, u, v;
  };
  const glm::vec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  const Face faces[6] = {{x, y, z}, {-x, z, y}, {y, z, x}, {-y, x, z}, {z, x, y}, {-z, y, x}};
  for (const Face& f : faces) {
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    const glm::vec2 corners[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const auto& c : corners) {
      mesh.positions.push_back(h * (f.n + c.x * f.u + c.y * f.v));
      mesh.normals.push_back(f.n);
    }
    mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return mesh;
}

Mesh make_plane(float width, float depth) {
  Mesh mesh;
  const float hw = 0.5f * width, hd = 0.5f * depth;
  // u = +z, v = +x: cross(u, v) = +y, the same corner order as make_box.
  mesh.positions = {{-hw, 0, -hd}, {-hw, 0, hd}, {hw, 0, hd}, {hw, 0, -hd}};
  mesh.normals.assign(4, glm::vec3(0.0f, 1.0f, 0.0f));
  mesh.indices = {0, 1, 2, 0, 2, 3};
  return mesh;
}

}  // namespace fss
