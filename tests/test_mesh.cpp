// Meshes: the primitives, Mesh::transform and loading every supported format through Assimp.
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include "test_util.h"
#include <glm/gtc/matrix_transform.hpp>
#include <unistd.h>

#include "fss/error.h"
#include "fss/mesh.h"

namespace fs = std::filesystem;

namespace {

constexpr float kTol = 1e-5f;

using TempDir = fss::test::TempDir;

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

void expect_vec_near(const glm::vec3& a, const glm::vec3& b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

void expect_unit_normals(const fss::Mesh& m) {
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (const auto& n : m.normals) ASSERT_NEAR(glm::length(n), 1.0f, kTol);
}

// Counter-clockwise seen from outside: the geometric normal of every triangle points away
// from `inside`.
void expect_outward_ccw(const fss::Mesh& m, const glm::vec3& inside) {
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
              c = m.positions[m.indices[3 * t + 2]];
    glm::vec3 g = glm::cross(b - a, c - a);
    ASSERT_GT(glm::length(g), 0.0f) << "degenerate triangle " << t;
    ASSERT_GT(glm::dot(g, (a + b + c) / 3.0f - inside), 0.0f) << "triangle " << t;
  }
}

// An aiScene holding one mesh, for Assimp's exporters.
std::unique_ptr<aiScene> to_ai_scene(const fss::Mesh& m) {
  auto s = std::make_unique<aiScene>();
  s->mRootNode = new aiNode();
  s->mRootNode->mNumMeshes = 1;
  s->mRootNode->mMeshes = new unsigned[1]{0};
  s->mNumMaterials = 1;
  s->mMaterials = new aiMaterial*[1]{new aiMaterial()};
  s->mNumMeshes = 1;
  s->mMeshes = new aiMesh*[1]{new aiMesh()};
  aiMesh* am = s->mMeshes[0];
  am->mMaterialIndex = 0;
  am->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  am->mNumVertices = static_cast<unsigned>(m.positions.size());
  am->mVertices = new aiVector3D[am->mNumVertices];
  am->mNormals = new aiVector3D[am->mNumVertices];
  for (unsigned i = 0; i < am->mNumVertices; ++i) {
    am->mVertices[i] = aiVector3D(m.positions[i].x, m.positions[i].y, m.positions[i].z);
    am->mNormals[i] = aiVector3D(m.normals[i].x, m.normals[i].y, m.normals[i].z);
  }
  am->mNumFaces = static_cast<unsigned>(m.triangle_count());
  am->mFaces = new aiFace[am->mNumFaces];
  for (unsigned f = 0; f < am->mNumFaces; ++f) {
    am->mFaces[f].mNumIndices = 3;
    am->mFaces[f].mIndices = new unsigned[3]{m.indices[3 * f], m.indices[3 * f + 1], m.indices[3 * f + 2]};
  }
  return s;
}

}  // namespace

TEST(MeshPrimitive, SphereIsOnTheRadiusWithOutwardNormalsAndCcwFaces) {
  const float r = 0.7f;
  const int segments = 16;
  fss::Mesh m = fss::make_sphere(r, segments);
  const int rings = segments / 2;
  // Quads between the rings, one triangle per column at each pole.
  EXPECT_EQ(m.triangle_count(), static_cast<std::size_t>(2 * segments * (rings - 1)));
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    ASSERT_NEAR(glm::length(m.positions[i]), r, kTol);
    expect_vec_near(m.normals[i], m.positions[i] / r, kTol);
  }
  expect_unit_normals(m);
  expect_outward_ccw(m, glm::vec3(0.0f));
  expect_vec_near(m.min_corner(), glm::vec3(-r), kTol);
  expect_vec_near(m.max_corner(), glm::vec3(r), kTol);
}

TEST(MeshPrimitive, BoxIsFlatShadedWithOutwardCcwFaces) {
  const glm::vec3 size(1.0f, 2.0f, 3.0f);
  fss::Mesh m = fss::make_box(size);
  EXPECT_EQ(m.positions.size(), 24u);  // four vertices per face, none shared
  EXPECT_EQ(m.triangle_count(), 12u);
  expect_unit_normals(m);
  expect_outward_ccw(m, glm::vec3(0.0f));
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
              c = m.positions[m.indices[3 * t + 2]];
    glm::vec3 g = glm::normalize(glm::cross(b - a, c - a));
    for (int k = 0; k < 3; ++k) expect_vec_near(m.normals[m.indices[3 * t + k]], g, kTol);
  }
  expect_vec_near(m.min_corner(), -0.5f * size, kTol);
  expect_vec_near(m.max_corner(), 0.5f * size, kTol);
}

TEST(MeshPrimitive, PlaneFacesUpCcwSeenFromAbove) {
  fss::Mesh m = fss::make_plane(2.0f, 4.0f);
  EXPECT_EQ(m.triangle_count(), 2u);
  for (const auto& n : m.normals) expect_vec_near(n, glm::vec3(0, 1, 0), kTol);
  expect_outward_ccw(m, glm::vec3(0.0f, -1.0f, 0.0f));
  expect_vec_near(m.min_corner(), glm::vec3(-1, 0, -2), kTol);
  expect_vec_near(m.max_corner(), glm::vec3(1, 0, 2), kTol);
}

TEST(MeshBounds, EmptyMeshHasZeroCorners) {
  fss::Mesh m;
  EXPECT_EQ(m.min_corner(), glm::vec3(0.0f));
  EXPECT_EQ(m.max_corner(), glm::vec3(0.0f));
}

TEST(MeshTransform, MovesPositionsAndKeepsNormalsUnitAndPerpendicular) {
  fss::Mesh m = fss::make_box(glm::vec3(1.0f));
  // A non-uniform scale: normals must follow the inverse transpose to stay perpendicular.
  glm::mat4 t = glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3)) *
                glm::rotate(glm::mat4(1.0f), glm::radians(30.0f), glm::vec3(0, 0, 1)) *
                glm::scale(glm::mat4(1.0f), glm::vec3(2, 1, 1));
  fss::Mesh moved = m;
  moved.transform(t);
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    expect_vec_near(moved.positions[i], glm::vec3(t * glm::vec4(m.positions[i], 1.0f)), kTol);
  expect_unit_normals(moved);
  for (std::size_t tri = 0; tri < moved.triangle_count(); ++tri) {
    glm::vec3 a = moved.positions[moved.indices[3 * tri]], b = moved.positions[moved.indices[3 * tri + 1]];
    EXPECT_NEAR(glm::dot(b - a, moved.normals[moved.indices[3 * tri]]), 0.0f, kTol);
  }
  expect_outward_ccw(moved, glm::vec3(1, 2, 3));
}

TEST(MeshTransform, MirrorKeepsCcwAsFront) {
  fss::Mesh m = fss::make_sphere(1.0f, 12);
  m.transform(glm::scale(glm::mat4(1.0f), glm::vec3(-1, 1, 1)));
  expect_outward_ccw(m, glm::vec3(0.0f));
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    expect_vec_near(m.normals[i], m.positions[i], kTol);
}

// Every format Assimp writes round-trips: same triangle count, same bounds.
TEST(MeshLoad, EachExportedFormatLoadsWithTheRightTrianglesAndBounds) {
  TempDir dir;
  fss::Mesh box = fss::make_box(glm::vec3(1.0f, 2.0f, 3.0f));
  box.transform(glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, 1.0f, -2.0f)));
  fss::Mesh sphere = fss::make_sphere(0.5f, 12);
  const struct {
    const char* format;
    const char* extension;
  } formats[] = {{"obj", "obj"}, {"ply", "ply"}, {"stl", "stl"}, {"gltf2", "gltf"}, {"glb2", "glb"}};
  for (const auto& [name, source] : {std::pair<const char*, const fss::Mesh*>{"box", &box},
                                     std::pair<const char*, const fss::Mesh*>{"sphere", &sphere}}) {
    auto ai = to_ai_scene(*source);
    for (const auto& f : formats) {
      SCOPED_TRACE(std::string(name) + "." + f.extension);
      fs::path file = dir.path() / (std::string(name) + "." + f.extension);
      Assimp::Exporter exporter;
      ASSERT_EQ(exporter.Export(ai.get(), f.format, file.string()), aiReturn_SUCCESS)
          << exporter.GetErrorString();
      fss::Mesh m = fss::load_mesh(file);
      EXPECT_EQ(m.triangle_count(), source->triangle_count());
      expect_vec_near(m.min_corner(), source->min_corner(), kTol);
      expect_vec_near(m.max_corner(), source->max_corner(), kTol);
      expect_unit_normals(m);
    }
  }
}

TEST(MeshLoad, HandWrittenOffWithQuadsIsTriangulated) {
  TempDir dir;
  fs::path file = dir.path() / "cube.off";
  write(file,
        "OFF\n"
        "# a unit cube from (0,0,0) to (1,2,3), six quads\n"
        "8 6 0\n"
        "0 0 0\n1 0 0\n1 2 0\n0 2 0\n0 0 3\n1 0 3\n1 2 3\n0 2 3\n"
        "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 0 4 7 3\n4 1 2 6 5\n");
  fss::Mesh m = fss::load_mesh(file);
  EXPECT_EQ(m.triangle_count(), 12u);
  expect_vec_near(m.min_corner(), glm::vec3(0, 0, 0), kTol);
  expect_vec_near(m.max_corner(), glm::vec3(1, 2, 3), kTol);
  expect_unit_normals(m);
}

TEST(MeshLoad, MissingCorruptAndEmptyFilesThrowInputErrorNamingTheFile) {
  TempDir dir;
  write(dir.path() / "corrupt.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                    "end_header\n0 0\n");
  write(dir.path() / "corrupt.glb", std::string("glTF\x02\x00\x00\x00garbage garbage", 23));
  write(dir.path() / "empty.obj", "");
  write(dir.path() / "lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n");
  for (const char* name : {"missing.obj", "corrupt.ply", "corrupt.glb", "empty.obj", "lines.obj"}) {
    SCOPED_TRACE(name);
    fs::path file = dir.path() / name;
    try {
      fss::load_mesh(file);
      ADD_FAILURE() << "no InputError for " << name;
    } catch (const fss::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string() + ": cannot read mesh: "), std::string::npos)
          << e.what();
    }
  }
}

// Files whose data do not match their header: Assimp's readers let these through (an OFF face
// index out of range came out as a different mesh, exit 0) or read out of bounds (a binary PLY
// cut short crashed, an out-of-range PLY index crashed). Each is InputError with what is wrong.
TEST(MeshLoad, DataThatContradictsTheHeaderIsRefusedWithWhatIsWrong) {
  TempDir dir;
  const std::string tri = "0 0 0\n1 0 0\n0 1 0\n";
  const std::string ply_head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                               "property float y\nproperty float z\nelement face 1\n"
                               "property list uchar int vertex_indices\nend_header\n";
  std::string binary = "ply\nformat binary_little_endian 1.0\nelement vertex 300\nproperty float x\n"
                       "property float y\nproperty float z\nelement face 100\n"
                       "property list uchar int vertex_indices\nend_header\n";
  binary += std::string(600, '\0');  // 50 of the 300 vertices, no faces
  // One triangle in binary, then with its face's length set to `n` and an index set to `i`.
  auto binary_triangle = [](unsigned char n, int i, const std::string& tail) {
    std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                    "property float y\nproperty float z\nelement face 1\n"
                    "property list uchar int vertex_indices\nend_header\n";
    const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    s.append(reinterpret_cast<const char*>(v), sizeof v);
    s.push_back(static_cast<char>(n));
    const int f[3] = {0, i, 2};
    s.append(reinterpret_cast<const char*>(f), 4u * n);
    return s + tail;
  };
  const struct {
    const char* name;
    std::string text;
    const char* expect;
  } cases[] = {
      {"index.off", "OFF\n3 1 0\n" + tri + "3 0 1 9\n", "face 0: vertex index 9 is out of range"},
      {"negative.off", "OFF\n3 1 0\n" + tri + "3 0 -1 2\n", "vertex index -1 is out of range"},
      {"fewfaces.off", "OFF\n3 2 0\n" + tri + "3 0 1 2\n", "declares 2 faces, the file holds 1"},
      {"fewverts.off", "OFF\n4 1 0\n" + tri, "declares 4 vertices, the file holds 3"},
      {"counts.off", "OFF\nthree 1 0\n" + tri, "expected the OFF counts"},
      {"index.ply", ply_head + tri + "3 0 1 7\n", "face 0: vertex index 7 is out of range"},
      {"short.ply", ply_head + tri + "3 0 1\n", "face 0: expected 3 items of vertex_indices"},
      {"cut.ply", ply_head + tri, "declares 1 face elements, the file holds 0"},
      {"binary.ply", binary, "declares 300 vertex elements, the file holds 50 (cut short?)"},
      // The libFuzzer find (docs/reliability.md): a binary face of no indices, which made
      // Assimp's post-processing abort, with bytes left over after it.
      {"empty-face.ply", binary_triangle(0, 1, std::string(12, '\x81')), "face 0: expected 3 or more vertex indices, got 0"},
      {"binary-index.ply", binary_triangle(3, 5, ""), "face 0: vertex index 5 is out of range"},
      {"twice.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nelement vertex 3\n"
                    "property float y\nend_header\n", "element vertex is declared twice"},
      // Named as another format, read by Assimp's PLY reader all the same (a fuzz find).
      {"ply-inside.gltf", "ply\nformat binary_little_endia\nelement vertex 3\nend_header\n", "unknown PLY format"},
      {"binary-tail.ply", binary_triangle(3, 1, "junk"), "4 bytes after the last declared element"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path file = dir.path() / c.name;
    write(file, c.text);
    try {
      fss::load_mesh(file);
      ADD_FAILURE() << "no InputError for " << c.name;
    } catch (const fss::InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(file.string() + ": cannot read mesh: "), std::string::npos) << msg;
      EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
    }
  }
}

TEST(MeshLoad, CgalMeshesLoadWhenPresent) {
  const fs::path dir = fs::path(FSS_SOURCE_DIR) / "data" / "meshes";
  const struct {
    const char* file;
    std::size_t triangles;  // from each file's OFF header
  } meshes[] = {{"bunny00.off", 75408}};
  bool any = false;
  for (const auto& mesh : meshes) {
    fs::path file = dir / mesh.file;
    if (!fs::exists(file)) continue;
    any = true;
    SCOPED_TRACE(mesh.file);
    fss::Mesh m = fss::load_mesh(file);
    EXPECT_EQ(m.triangle_count(), mesh.triangles);
    expect_unit_normals(m);
    glm::vec3 extent = m.max_corner() - m.min_corner();
    EXPECT_GT(glm::length(extent), 0.0f);
  }
  if (!any) GTEST_SKIP() << "no CGAL meshes in " << dir;
}

// Coordinates near float's limit: the mesh's extent overflows float, and the crease grouping
// used to compute a cell index that did not fit a long long (undefined behaviour under UBSan,
// found by fuzz/fuzz_mesh.cpp). It loads, with unit normals.
TEST(MeshLoad, CoordinatesNearFloatsLimitLoad) {
  TempDir dir;
  const fs::path file = dir.path() / "huge.obj";
  write(file, "v -3e38 0 0\nv 3e38 0 0\nv 0 3e38 0\nv 0 0 3e38\nf 1 2 3\nf 1 2 4\n");
  const fss::Mesh m = fss::load_mesh(file);
  EXPECT_EQ(m.triangle_count(), 2u);
  for (const auto& n : m.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-3f);
}
