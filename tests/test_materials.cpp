// Materials and normals of loaded models: glTF base colour factors and textures (external and
// embedded), OBJ/MTL diffuse colours, how [[object]] color combines with them, the GPU and
// the reference shading with them, faceted meshes keeping flat normals, and welding that keeps
// vertices apart where normal or texture coordinates differ. Every model is written here.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "fss/error.h"
#include "fss/image.h"
#include "fss/mesh.h"
#include "fss/prepare.h"
#include "fss/renderer.h"
#include "fss/tools/reference.h"
#include "test_util.h"

namespace fss {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = static_cast<std::uint8_t>(bytes[i]);
    const std::uint32_t b1 = i + 1 < bytes.size() ? static_cast<std::uint8_t>(bytes[i + 1]) : 0;
    const std::uint32_t b2 = i + 2 < bytes.size() ? static_cast<std::uint8_t>(bytes[i + 2]) : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return out;
}

template <typename T>
void append_bytes(std::string& buf, const std::vector<T>& v) {
  buf.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

// A glTF 2.0 file with one unit quad standing on y = 0 in the plane z = 0, facing +z:
// x in [-0.5, 0.5], y in [0, 1]. Its texture coordinates put the image's top-left corner at
// the quad's top-left (glTF: uv (0, 0) is the image's first texel). `material` is the JSON of
// materials[0] ("" = the primitive has no material); `extra` adds top-level members.
void write_quad_gltf(const fs::path& file, const std::string& material, const std::string& extra = "") {
  const std::vector<float> pos = {-0.5f, 0, 0, 0.5f, 0, 0, 0.5f, 1, 0, -0.5f, 1, 0};
  const std::vector<float> nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  const std::vector<float> uv = {0, 1, 1, 1, 1, 0, 0, 0};
  const std::vector<std::uint16_t> idx = {0, 1, 2, 0, 2, 3};
  std::string buf;
  append_bytes(buf, pos);
  append_bytes(buf, nrm);
  append_bytes(buf, uv);
  append_bytes(buf, idx);
  std::string json = R"({"asset":{"version":"2.0"},)";
  json += R"("buffers":[{"byteLength":)" + std::to_string(buf.size()) +
          R"(,"uri":"data:application/octet-stream;base64,)" + base64(buf) + R"("}],)";
  json += R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},)"
          R"({"buffer":0,"byteOffset":48,"byteLength":48},)"
          R"({"buffer":0,"byteOffset":96,"byteLength":32},)"
          R"({"buffer":0,"byteOffset":128,"byteLength":12}],)";
  json += R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3",)"
          R"("min":[-0.5,0,0],"max":[0.5,1,0]},)"
          R"({"bufferView":1,"componentType":5126,"count":4,"type":"VEC3"},)"
          R"({"bufferView":2,"componentType":5126,"count":4,"type":"VEC2"},)"
          R"({"bufferView":3,"componentType":5123,"count":6,"type":"SCALAR"}],)";
  json += R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2},)"
          R"("indices":3)";
  json += material.empty() ? "}]}]," : R"(,"material":0}]}],"materials":[)" + material + "],";
  json += extra;
  json += R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
  write(file, json);
}

// An 8 x 8 PNG in quadrants (sRGB bytes): top-left green, top-right blue, bottom-left red,
// bottom-right white.
void write_quadrant_png(const fs::path& file) {
  const int n = 8;
  std::vector<std::uint8_t> px(n * n * 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const bool right = x >= n / 2, bottom = y >= n / 2;
      const std::array<std::uint8_t, 3> c = !bottom ? (right ? std::array<std::uint8_t, 3>{0, 0, 255}
                                                             : std::array<std::uint8_t, 3>{0, 255, 0})
                                                    : (right ? std::array<std::uint8_t, 3>{255, 255, 255}
                                                             : std::array<std::uint8_t, 3>{255, 0, 0});
      std::copy(c.begin(), c.end(), px.begin() + (y * n + x) * 3);
    }
  write_png(file, n, n, 3, px.data());
}

const char* kTexturedMaterial = R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}})";

// The quad seen straight on by an orthographic camera: image right = +x, top = +y, the view
// [-0.75, 0.75] x [-0.25, 1.25]; a square light in front of it, the receiver y = 0 under it.
Scene quad_scene(const fs::path& mesh, int size) {
  Scene s;
  s.file = "quad_scene";
  s.render.width = size;
  s.render.height = size;
  s.render.technique = "sampled";
  s.camera.projection = Camera::Projection::Orthographic;
  s.camera.position = {0.0f, 0.5f, 5.0f};
  s.camera.target = {0.0f, 0.5f, 0.0f};
  s.camera.up = {0.0f, 1.0f, 0.0f};
  s.camera.half_height = 0.75f;
  s.background.color = {0.5f, 0.5f, 0.5f};
  Object o;
  o.shape = Object::Shape::Mesh;
  o.mesh = mesh;
  s.objects.push_back(o);
  Light l;
  l.type = Light::Type::Rect;
  l.center = {0.0f, 0.8f, 2.0f};
  l.normal = glm::normalize(glm::vec3(0.0f, -0.15f, -1.0f));
  l.size = {0.5f, 0.5f};
  l.parts = 16;
  l.color = {0.5f, 0.5f, 0.5f};  // keeps the lit colours well below saturation
  s.lights.push_back(l);
  return s;
}

// Where pixel (x, y) of quad_scene looks on the plane z = 0, in quad coordinates: (0, 0) is
// the quad's bottom-left corner, (1, 1) its top-right.
glm::vec2 quad_coords(int x, int y, int size) {
  const float wx = (-1.0f + 2.0f * (x + 0.5f) / size) * 0.75f;
  const float wy = 0.5f + (1.0f - 2.0f * (y + 0.5f) / size) * 0.75f;
  return {wx + 0.5f, wy};
}

// Mean sRGB colour (0-255) over the pixels whose quad coordinates are inside [lo, hi] (a
// margin from the quad's and the quadrants' edges keeps filtering and edges out).
glm::dvec3 mean_colour(const Frame& f, glm::vec2 lo, glm::vec2 hi, int* count = nullptr) {
  glm::dvec3 sum(0.0);
  int n = 0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const glm::vec2 q = quad_coords(x, y, f.width);
      if (q.x < lo.x || q.x > hi.x || q.y < lo.y || q.y > hi.y) continue;
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * f.width + x);
      sum += glm::dvec3(f.composite[i], f.composite[i + 1], f.composite[i + 2]);
      ++n;
    }
  if (count) *count = n;
  return n ? sum / static_cast<double>(n) : sum;
}

// Every channel of every pixel in the region, to check "exactly zero" claims per pixel.
void expect_channel_zero(const Frame& f, glm::vec2 lo, glm::vec2 hi, int channel, int max_value) {
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const glm::vec2 q = quad_coords(x, y, f.width);
      if (q.x < lo.x || q.x > hi.x || q.y < lo.y || q.y > hi.y) continue;
      ASSERT_LE(f.composite[3 * (static_cast<std::size_t>(y) * f.width + x) + channel], max_value)
          << "channel " << channel << " at " << x << "," << y;
    }
}

// ---- loading ----

TEST(MaterialLoad, GltfBaseColorFactorIsThePartsMaterial) {
  test::TempDir dir("fss_mat");
  write_quad_gltf(dir / "red.gltf", R"({"pbrMetallicRoughness":{"baseColorFactor":[1,0.25,0,1]}})");
  Model m = load_model(dir / "red.gltf");
  ASSERT_EQ(m.parts.size(), 1u);
  EXPECT_TRUE(m.parts[0].material.from_file);
  EXPECT_FLOAT_EQ(m.parts[0].material.base_color.r, 1.0f);
  EXPECT_FLOAT_EQ(m.parts[0].material.base_color.g, 0.25f);  // linear, as written
  EXPECT_FLOAT_EQ(m.parts[0].material.base_color.b, 0.0f);
  EXPECT_FALSE(m.parts[0].material.texture);
  ASSERT_EQ(m.parts[0].mesh.uvs.size(), m.parts[0].mesh.positions.size());
  // glTF's uv (0, 1) (the image's bottom-left) at the bottom-left corner becomes v = 0.
  for (std::size_t i = 0; i < m.parts[0].mesh.positions.size(); ++i) {
    const glm::vec3 p = m.parts[0].mesh.positions[i];
    EXPECT_NEAR(m.parts[0].mesh.uvs[i].x, p.x + 0.5f, 1e-6f);
    EXPECT_NEAR(m.parts[0].mesh.uvs[i].y, p.y, 1e-6f);
  }
}

TEST(MaterialLoad, PrimitiveWithoutMaterialAndFormatsWithoutMaterialsHaveNone) {
  test::TempDir dir("fss_mat");
  write_quad_gltf(dir / "plain.gltf", "");
  write(dir / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  write(dir / "tri.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  write(dir / "tri.stl",
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nendsolid t\n");
  for (const char* name : {"plain.gltf", "tri.obj", "tri.off", "tri.stl"}) {
    SCOPED_TRACE(name);
    Model m = load_model(dir / name);
    ASSERT_EQ(m.parts.size(), 1u);
    EXPECT_FALSE(m.parts[0].material.from_file);
    EXPECT_FALSE(m.parts[0].material.texture);
  }
}

TEST(MaterialLoad, ObjMtlDiffuseColoursMakeOnePartPerMaterial) {
  test::TempDir dir("fss_mat");
  write(dir / "two.mtl", "newmtl Red\nKd 1 0 0\nnewmtl Blue\nKd 0 0 1\n");
  write(dir / "two.obj",
        "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 3 0 0\nv 2 1 0\n"
        "usemtl Red\nf 1 2 3\nusemtl Blue\nf 4 5 6\n");
  Model m = load_model(dir / "two.obj");
  ASSERT_EQ(m.parts.size(), 2u);
  for (const auto& part : m.parts) {
    ASSERT_TRUE(part.material.from_file);
    ASSERT_EQ(part.mesh.triangle_count(), 1u);
    // The red triangle is the one at x < 1.
    const bool red = part.mesh.max_corner().x <= 1.0f;
    EXPECT_EQ(part.material.base_color, red ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1));
  }
  EXPECT_EQ(load_mesh(dir / "two.obj").triangle_count(), 2u);  // merged: both parts
}

TEST(MaterialLoad, ExternalAndEmbeddedTexturesDecodeToTheSamePixels) {
  test::TempDir dir("fss_mat");
  write_quadrant_png(dir / "quadrants.png");
  write_quad_gltf(dir / "external.gltf", kTexturedMaterial,
                  R"("textures":[{"source":0}],"images":[{"uri":"quadrants.png"}],)");
  write_quad_gltf(dir / "embedded.gltf", kTexturedMaterial,
                  R"("textures":[{"source":0}],"images":[{"uri":"data:image/png;base64,)" +
                      base64(read_bytes(dir / "quadrants.png")) + R"("}],)");
  const Image expected = read_rgb_image(dir / "quadrants.png");
  for (const char* name : {"external.gltf", "embedded.gltf"}) {
    SCOPED_TRACE(name);
    Model m = load_model(dir / name);
    ASSERT_EQ(m.parts.size(), 1u);
    ASSERT_TRUE(m.parts[0].material.texture);
    const Image& t = *m.parts[0].material.texture;
    EXPECT_EQ(t.width, 8);
    EXPECT_EQ(t.height, 8);
    EXPECT_EQ(t.pixels, expected.pixels);
    EXPECT_EQ(m.parts[0].material.base_color, glm::vec3(1.0f));  // glTF's default factor
  }
}

TEST(MaterialLoad, MissingOrCorruptTextureIsInputErrorNamingBothFiles) {
  test::TempDir dir("fss_mat");
  write(dir / "broken.png", "not a png at all");
  write_quad_gltf(dir / "missing.gltf", kTexturedMaterial,
                  R"("textures":[{"source":0}],"images":[{"uri":"nowhere.png"}],)");
  write_quad_gltf(dir / "corrupt.gltf", kTexturedMaterial,
                  R"("textures":[{"source":0}],"images":[{"uri":"broken.png"}],)");
  for (const auto& [name, texture, expect] :
       {std::tuple<const char*, const char*, const char*>{"missing.gltf", "nowhere.png", "not found"},
        {"corrupt.gltf", "broken.png", "cannot decode image"}}) {
    SCOPED_TRACE(name);
    try {
      load_model(dir / name);
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find((dir / name).string()), std::string::npos) << what;
      EXPECT_NE(what.find(texture), std::string::npos) << what;
      EXPECT_NE(what.find(expect), std::string::npos) << what;
      EXPECT_NE(what.find("base colour texture"), std::string::npos) << what;
    }
  }
}

// ---- normals and welding ----

bool is_axis(const glm::vec3& n) {
  for (int a = 0; a < 3; ++a)
    for (float s : {-1.0f, 1.0f}) {
      glm::vec3 e(0.0f);
      e[a] = s;
      if (glm::length(n - e) < 1e-5f) return true;
    }
  return false;
}

// The unit cube: corner i (0-based) of the OBJ's `v` lines, and its twelve triangles as 1-based
// OBJ indices, counter-clockwise from outside, two per face in the order -z, +z, -y, +y, -x, +x.
const char* kCubeVertices = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n";
glm::vec3 cube_corner(int i) {
  return glm::vec3(i == 1 || i == 2 || i == 5 || i == 6, i == 2 || i == 3 || i == 6 || i == 7, i >= 4);
}
const int kCubeFaces[12][3] = {{1, 4, 3}, {1, 3, 2}, {5, 6, 7}, {5, 7, 8}, {1, 2, 6}, {1, 6, 5},
                               {4, 8, 7}, {4, 7, 3}, {1, 5, 8}, {1, 8, 4}, {2, 3, 7}, {2, 7, 6}};

std::string str(const glm::vec3& v) {
  return fmt::format("{} {} {}", v.x, v.y, v.z);
}

// Every corner's normal is its own triangle's normal, within 1e-5.
void expect_flat_normals(const Mesh& m) {
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const auto a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
    const glm::vec3 face = glm::normalize(glm::cross(m.positions[b] - m.positions[a],
                                                     m.positions[c] - m.positions[a]));
    for (auto v : {a, b, c}) EXPECT_LT(glm::length(m.normals[v] - face), 1e-5f) << "triangle " << t;
  }
}

// Writes each (name, text) file, loads it and expects the faceted unit cube.
void expect_faceted_boxes(const std::vector<std::pair<std::string, std::string>>& files) {
  test::TempDir dir("fss_mat");
  for (const auto& [name, text] : files) {
    SCOPED_TRACE(name);
    write(dir / name, text);
    const Mesh m = load_mesh(dir / name);
    EXPECT_EQ(m.triangle_count(), 12u);
    EXPECT_EQ(m.positions.size(), 24u);  // four corners per face: none shared across a crease
    for (const auto& n : m.normals) EXPECT_TRUE(is_axis(n)) << str(n);
    expect_flat_normals(m);
  }
}

TEST(MeshNormals, BoxWithoutNormalsInTheFileStaysFaceted) {
  // OFF is indexed (shared corners) in Assimp, the OBJ too once welded: the crease split
  // must happen in both.
  std::string obj = kCubeVertices, off = "OFF\n8 12 0\n";
  for (int i = 0; i < 8; ++i) off += str(cube_corner(i)) + "\n";
  for (const auto& f : kCubeFaces) {
    obj += fmt::format("f {} {} {}\n", f[0], f[1], f[2]);
    off += fmt::format("3 {} {} {}\n", f[0] - 1, f[1] - 1, f[2] - 1);
  }
  expect_faceted_boxes({{"box.obj", obj}, {"box.off", off}});
}

TEST(MeshNormals, NormalsInTheFileAreKeptAndNotWeldedAcrossFaces) {
  // OBJ with one vn per face on shared positions; the STL's facets carry their normals.
  std::string obj = std::string(kCubeVertices) +
                    "vn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\nvn 0 1 0\nvn -1 0 0\nvn 1 0 0\n";
  std::string stl = "solid box\n";
  for (int t = 0; t < 12; ++t) {
    const auto& f = kCubeFaces[t];
    const int n = t / 2 + 1;
    obj += fmt::format("f {}//{} {}//{} {}//{}\n", f[0], n, f[1], n, f[2], n);
    const glm::vec3 a = cube_corner(f[0] - 1), b = cube_corner(f[1] - 1), c = cube_corner(f[2] - 1);
    stl += "facet normal " + str(glm::normalize(glm::cross(b - a, c - a))) + "\nouter loop\n";
    for (const glm::vec3& p : {a, b, c}) stl += "vertex " + str(p) + "\n";
    stl += "endloop\nendfacet\n";
  }
  stl += "endsolid box\n";
  expect_faceted_boxes({{"box_vn.obj", obj}, {"box.stl", stl}});
}

TEST(MeshNormals, SmoothSurfaceWithoutNormalsStaysSmooth) {
  test::TempDir dir("fss_mat");
  // A 16-segment sphere (22.5 degrees between neighbouring faces), positions only.
  const Mesh sphere = make_sphere(0.5f, 16);
  std::string obj;
  for (const auto& p : sphere.positions) obj += "v " + str(p) + "\n";
  for (std::size_t t = 0; t < sphere.triangle_count(); ++t)
    obj += fmt::format("f {} {} {}\n", sphere.indices[3 * t] + 1, sphere.indices[3 * t + 1] + 1,
                       sphere.indices[3 * t + 2] + 1);
  write(dir / "sphere.obj", obj);
  const Mesh m = load_mesh(dir / "sphere.obj");
  EXPECT_EQ(m.triangle_count(), sphere.triangle_count());
  // Smooth: every normal within 8 degrees of the radial direction (a flat facet's normal is
  // up to ~16 degrees off at its corners), and one vertex per position (no crease splits).
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    EXPECT_GT(glm::dot(m.normals[i], glm::normalize(m.positions[i])), std::cos(glm::radians(8.0f))) << i;
  EXPECT_LE(m.positions.size(), sphere.positions.size());
}

TEST(MeshNormals, WeldingKeepsVerticesThatDifferInTextureCoordinates) {
  test::TempDir dir("fss_mat");
  // Two triangles sharing an edge whose corners have different uvs on each side (a seam).
  write(dir / "seam.obj",
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nvt 0.25 0.25\n"
        "f 1/1 2/2 3/3\nf 1/6 3/5 4/4\n");
  const Mesh m = load_mesh(dir / "seam.obj");
  EXPECT_EQ(m.positions.size(), 6u);
  ASSERT_EQ(m.uvs.size(), 6u);
  for (const auto& n : m.normals) EXPECT_LT(glm::length(n - glm::vec3(0, 0, 1)), 1e-6f);
}

TEST(MeshNormals, GltfWithoutNormalsGetsFlatNormals) {
  test::TempDir dir("fss_mat");
  // A roof: two quads meeting at 30 degrees along a ridge, one shared ridge edge. glTF 2.0
  // (3.7.2.1) asks for flat normals when the file has none, even at such a shallow angle.
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 1, 0.2679492f, 1, 0, 0.2679492f, 1,
                                  1, 0, 2, 0, 0, 2};
  const std::vector<std::uint16_t> idx = {0, 3, 2, 0, 2, 1, 3, 5, 4, 3, 4, 2};
  std::string buf;
  append_bytes(buf, pos);
  append_bytes(buf, idx);
  write(dir / "roof.gltf",
        R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":)" + std::to_string(buf.size()) +
            R"(,"uri":"data:application/octet-stream;base64,)" + base64(buf) +
            R"("}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":72},)"
            R"({"buffer":0,"byteOffset":72,"byteLength":24}],"accessors":[)"
            R"({"bufferView":0,"componentType":5126,"count":6,"type":"VEC3","min":[0,0,0],"max":[1,0.2679492,2]},)"
            R"({"bufferView":1,"componentType":5123,"count":12,"type":"SCALAR"}],)"
            R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],)"
            R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})");
  const Mesh m = load_mesh(dir / "roof.gltf");
  ASSERT_EQ(m.triangle_count(), 4u);
  EXPECT_EQ(m.positions.size(), 8u);  // the ridge's two vertices split, one per side
  expect_flat_normals(m);
}

// ---- scene colour and materials ----

TEST(MaterialScene, FileFactorAppliesUnlessTheSceneSetsColor) {
  test::TempDir dir("fss_mat");
  write_quad_gltf(dir / "red.gltf", R"({"pbrMetallicRoughness":{"baseColorFactor":[1,0,0,1]}})");
  write(dir / "plain.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string text = "[[object]]\nmesh = \"red.gltf\"\n"
                           "[[object]]\nmesh = \"red.gltf\"\ncolor = [0, 0, 1]\n"
                           "[[object]]\nmesh = \"plain.obj\"\n"
                           "[[light]]\n";
  Scene s = parse_scene(text, "materials.toml", dir.path());
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_FALSE(s.objects[0].color_set);
  EXPECT_TRUE(s.objects[1].color_set);
  SceneGeometry g = build_geometry(s);
  ASSERT_EQ(g.items.size(), 3u);
  EXPECT_EQ(g.items[0].color, glm::vec3(1, 0, 0));  // the file's factor
  EXPECT_EQ(g.items[1].color, glm::vec3(0, 0, 1));  // the scene's colour wins
  // No material in the file: the default colour, 0.8 sRGB.
  EXPECT_NEAR(g.items[2].color.r, 0.6038273f, 1e-6f);
}

// ---- rendering ----

TEST(MaterialRender, RedBaseColorFactorRendersRedOnGpuAndReferenceAlike) {
  test::gl_context();
  test::TempDir dir("fss_mat");
  write_quad_gltf(dir / "red.gltf", R"({"pbrMetallicRoughness":{"baseColorFactor":[1,0,0,1]}})");
  const int size = 64;
  Scene s = quad_scene(dir / "red.gltf", size);
  PreparedScene p = prepare_scene(s);
  const Frame gpu = Renderer(p).render();
  const Frame ref = render_reference(p, {.samples = 64, .seed = 1, .progress = false});
  const glm::vec2 lo(0.05f, 0.05f), hi(0.95f, 0.95f);
  int n = 0;
  const glm::dvec3 g = mean_colour(gpu, lo, hi, &n), r = mean_colour(ref, lo, hi);
  std::printf("red quad, mean sRGB over %d pixels: GPU %.2f %.2f %.2f, reference %.2f %.2f %.2f\n",
              n, g.r, g.g, g.b, r.r, r.g, r.b);
  ASSERT_GT(n, 500);
  // Red: R above 0.5 (the ambient 0.3 alone encodes to sRGB 0.58), G and B exactly zero.
  EXPECT_GT(g.r, 0.5 * 255);
  for (const Frame* f : {&gpu, &ref}) {
    expect_channel_zero(*f, lo, hi, 1, 0);
    expect_channel_zero(*f, lo, hi, 2, 0);
  }
  // Same albedo and shading model: the means agree to 1 % of full scale (the GPU's 16 light
  // parts against 64 jittered reference rays per pixel).
  EXPECT_NEAR(g.r, r.r, 0.01 * 255);
}

TEST(MaterialRender, BaseColorTextureShowsItsQuadrantsOnGpuAndReference) {
  test::gl_context();
  test::TempDir dir("fss_mat");
  write_quadrant_png(dir / "quadrants.png");
  write_quad_gltf(dir / "textured.gltf", kTexturedMaterial,
                  R"("textures":[{"source":0}],"images":[{"uri":"quadrants.png"}],)");
  const int size = 96;
  Scene s = quad_scene(dir / "textured.gltf", size);
  PreparedScene p = prepare_scene(s);
  const Frame gpu = Renderer(p).render();
  const Frame ref = render_reference(p, {.samples = 64, .seed = 1, .progress = false});
  if (const char* out = std::getenv("FSS_TEST_WRITE_PNG"); out && *out) {
    write_png(fs::path(out) / "materials_textured_gpu.png", gpu.width, gpu.height, 3, gpu.composite.data());
    write_png(fs::path(out) / "materials_textured_reference.png", ref.width, ref.height, 3, ref.composite.data());
  }
  // Quadrants in quad coordinates (y up), 0.1 away from the quadrants' edges and the quad's.
  struct Quadrant {
    const char* name;
    glm::vec2 lo, hi;
    glm::ivec3 lit;  // which channels the texel has (1) and which are zero (0)
  };
  const Quadrant quadrants[4] = {{"top-left green", {0.1f, 0.6f}, {0.4f, 0.9f}, {0, 1, 0}},
                                 {"top-right blue", {0.6f, 0.6f}, {0.9f, 0.9f}, {0, 0, 1}},
                                 {"bottom-left red", {0.1f, 0.1f}, {0.4f, 0.4f}, {1, 0, 0}},
                                 {"bottom-right white", {0.6f, 0.1f}, {0.9f, 0.4f}, {1, 1, 1}}};
  for (const Quadrant& q : quadrants) {
    SCOPED_TRACE(q.name);
    int n = 0;
    const glm::dvec3 g = mean_colour(gpu, q.lo, q.hi, &n), r = mean_colour(ref, q.lo, q.hi);
    std::printf("%s: %d pixels, GPU %.1f %.1f %.1f, reference %.1f %.1f %.1f\n", q.name, n, g.r,
                g.g, g.b, r.r, r.g, r.b);
    ASSERT_GT(n, 200);
    for (int c = 0; c < 3; ++c) {
      if (q.lit[c]) {
        EXPECT_GT(g[c], 0.5 * 255) << "channel " << c;
        EXPECT_NEAR(g[c], r[c], 0.01 * 255) << "channel " << c;
      } else {
        for (const Frame* f : {&gpu, &ref}) expect_channel_zero(*f, q.lo, q.hi, c, 0);
      }
    }
  }
}

TEST(MaterialRender, UntexturedColourIsExactlyTheFactorTimesShading) {
  test::gl_context();
  // The default path multiplies by a 1x1 white texel: a primitive's colour is exactly its
  // factor, so a sphere with colour c renders c * shading, the same bytes as colour 1 scaled.
  Scene s = test::sphere_over_plane(48, 0.5f, 0.25f, 0.5f, 16, "sampled");
  s.objects[0].color = {1.0f, 1.0f, 1.0f};
  const Frame white = Renderer(s).render();
  s.objects[0].color = {1.0f, 0.0f, 1.0f};
  const Frame magenta = Renderer(s).render();
  int sphere = 0;
  for (std::size_t i = 0; i < white.shadow.size(); ++i) {
    const glm::vec3 P = test::plane_point(static_cast<int>(i % 48), static_cast<int>(i / 48), 48);
    if (glm::length(glm::vec2(P.x, P.z)) > 0.2f) continue;
    ++sphere;
    EXPECT_EQ(magenta.composite[3 * i], white.composite[3 * i]);
    EXPECT_EQ(magenta.composite[3 * i + 1], 0);
    EXPECT_EQ(magenta.composite[3 * i + 2], white.composite[3 * i + 2]);
  }
  EXPECT_GT(sphere, 50);
}

}  // namespace
}  // namespace fss
