// fss bench: the model builder's exact claims (subdivision quadruples, the resize reaches the
// count, the PLY cache reads back) and a smoke run of the command on tiny models. No timing
// is asserted: the numbers belong in docs/benchmarks.md, not in a test.
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fss/tools/bench.h"
#include "bench/bench_models.h"
#include "fss/mesh.h"
#include "test_util.h"

namespace fss {
namespace {

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, sep)) out.push_back(f);
  return out;
}

// An open surface: a grid of n x n squares (2 n^2 triangles) with a boundary all round.
Mesh grid(int n) {
  Mesh m;
  for (int z = 0; z <= n; ++z)
    for (int x = 0; x <= n; ++x) m.positions.emplace_back(x, 0.01f * ((x * 7 + z * 3) % 5), z);
  auto v = [&](int x, int z) { return static_cast<std::uint32_t>(z * (n + 1) + x); };
  for (int z = 0; z < n; ++z)
    for (int x = 0; x < n; ++x)
      m.indices.insert(m.indices.end(), {v(x, z), v(x, z + 1), v(x + 1, z), v(x + 1, z), v(x, z + 1), v(x + 1, z + 1)});
  compute_vertex_normals(m);
  return m;
}

// Number of edges used by one triangle only (0 for a closed surface).
std::size_t boundary_edges(const Mesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (std::size_t t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      auto a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  return static_cast<std::size_t>(std::count_if(uses.begin(), uses.end(), [](auto& e) { return e.second == 1; }));
}

TEST(BenchModels, WeldClosesTheBoxAndSubdivisionQuadruples) {
  // make_box gives each face its own corners; welding makes one closed surface, where
  // V - E + F = 2, and midpoint subdivision adds one vertex per edge.
  Mesh s = weld_positions(make_box(glm::vec3(1.0f, 2.0f, 0.5f)));
  ASSERT_EQ(boundary_edges(s), 0u);
  for (int level = 0; level < 3; ++level) {
    const std::size_t F = s.triangle_count(), V = s.positions.size(), E = 3 * F / 2;
    EXPECT_EQ(V + F, E + 2);
    Mesh d = subdivide_midpoint(s);
    EXPECT_EQ(d.triangle_count(), 4 * F);
    EXPECT_EQ(d.positions.size(), V + E);
    EXPECT_EQ(d.normals.size(), d.positions.size());
    EXPECT_EQ(boundary_edges(d), 0u);
    s = std::move(d);
  }
}

TEST(BenchModels, ResizeReachesTheExactCountUpAndDown) {
  // A closed surface has an even count; odd targets take the one T-junction split.
  const Mesh box = subdivide_midpoint(weld_positions(make_box(glm::vec3(1.0f))));
  for (std::size_t target : {20u, 21u, 100u, 101u, 2000u, 5001u}) {
    ResizeReport r;
    Mesh m = resize_to_triangle_count(box, target, &r);
    EXPECT_EQ(m.triangle_count(), target);
    EXPECT_EQ(r.triangles, target);
    EXPECT_EQ(m.normals.size(), m.positions.size());
    for (auto i : m.indices) ASSERT_LT(i, m.positions.size());
  }
  // An open mesh reaches odd counts by splitting a boundary triangle.
  for (std::size_t target : {51u, 301u, 1001u}) {
    Mesh m = resize_to_triangle_count(grid(12), target);
    EXPECT_EQ(m.triangle_count(), target);
  }
  const Mesh sphere = make_sphere(1.0f, 24);
  ResizeReport up;
  resize_to_triangle_count(sphere, 5000, &up);
  EXPECT_GE(up.subdivisions, 1);
}

TEST(BenchModels, PlyCacheReadsBack) {
  test::TempDir dir("fss_bench_ply");
  Mesh m = resize_to_triangle_count(make_sphere(0.5f, 16), 300);
  const auto file = dir / "m.ply";
  write_ply(file, m, "fss-bench test key=1");
  std::string comment;
  std::size_t faces = 0;
  ASSERT_TRUE(read_ply_header(file, comment, faces));
  EXPECT_EQ(comment, "fss-bench test key=1");
  EXPECT_EQ(faces, 300u);
  Mesh back = load_mesh(file);
  EXPECT_EQ(back.triangle_count(), 300u);
  EXPECT_FALSE(read_ply_header(dir / "missing.ply", comment, faces));
}

TEST(BenchCli, SmokeRunWritesOneRowPerModelAndTechnique) {
  const std::filesystem::path meshes = std::filesystem::path(FSS_SOURCE_DIR) / "data" / "meshes";
  for (const char* f : {"bunny00.off", "refined_elephant.off", "armadillo.off"})
    if (!std::filesystem::exists(meshes / f))
      GTEST_SKIP() << (meshes / f).string() << " is missing (run scripts/setup.sh)";
  test::TempDir dir("fss_bench_cli");
  const std::string cmd = std::string(FSS_CLI) + " bench --models " + meshes.string() +
                          " -o " + dir.path().string() +
                          " --scale-counts 0.002 --width 64 --height 36 --frames 3 --warmup 1"
                          " --shadow-map-size 128 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string output;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) output.append(buf, n);
  const int status = ::pclose(p);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;

  std::ifstream csv(dir / "bench.csv");
  ASSERT_TRUE(csv) << output;
  std::string line;
  std::getline(csv, line);
  const auto header = split(line, ',');
  ASSERT_EQ(header.size(), 19u) << line;
  EXPECT_EQ(header[0], "model");
  std::vector<std::vector<std::string>> rows;
  while (std::getline(csv, line))
    if (!line.empty()) rows.push_back(split(line, ','));
  ASSERT_EQ(rows.size(), 5u * 4u * 2u);  // models x techniques x {rendered, reused}
  auto col = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::vector<std::string> models = {"Elephant", "Bunny", "Lucy", "Dog", "Boboboy"};
  const std::vector<std::string> techs = {"hard", "sampled", "fuzzy@paper", "fuzzy"};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    ASSERT_EQ(r.size(), header.size());
    EXPECT_EQ(r[col("model")], models[i / 8]);
    EXPECT_EQ(r[col("technique")], techs[i / 2 % 4]);
    EXPECT_EQ(r[col("maps")], i % 2 == 0 ? "rendered" : "reused");
    const long target = std::stol(r[col("target_triangles")]);
    const long tris = std::stol(r[col("triangles")]);
    EXPECT_GT(target, 0);
    EXPECT_LE(std::labs(tris - target), 1) << "model " << r[0];
    EXPECT_EQ(r[col("width")], "64");
    EXPECT_EQ(r[col("frames")], "3");
    const double frame_ms = std::stod(r[col("frame_ms")]), fps = std::stod(r[col("fps")]);
    EXPECT_GT(frame_ms, 0.0);
    EXPECT_NEAR(fps, 1000.0 / frame_ms, 0.01 * fps + 0.01);
    EXPECT_GE(std::stod(r[col("shadow_ms")]), 0.0);
    if (i % 2 == 1) EXPECT_EQ(std::stod(r[col("shadow_ms")]), 0.0);  // reused: no shadow pass
    // The casters as drawn into each map: never more than the model (LOD at most removes).
    EXPECT_GT(std::stol(r[col("caster_triangles")]), 0);
    EXPECT_LE(std::stol(r[col("caster_triangles")]), tris);
    EXPECT_GE(std::stod(r[col("main_ms")]), 0.0);
    EXPECT_GE(std::stoi(r[col("parts")]), 1);
    if (techs[i / 2 % 4] != "hard") EXPECT_EQ(r[col("parts")], "16");
  }
  // Techniques as fss eval writes them: NAME[:PARTS][@FIS]; a bad one is exit 2 naming it.
  const std::string specs = std::string(FSS_CLI) + " bench --models " + meshes.string() + " -o " +
                            (dir.path() / "specs").string() +
                            " --scale-counts 0.002 --width 32 --height 18 --frames 1 --warmup 0"
                            " --shadow-map-size 64 --only Elephant --techniques sampled:4,fuzzy:1,fuzzy:4@paper 2>&1";
  ASSERT_EQ(std::system(specs.c_str()), 0) << specs;
  std::ifstream spec_csv(dir.path() / "specs" / "bench.csv");
  std::string spec_text((std::istreambuf_iterator<char>(spec_csv)), std::istreambuf_iterator<char>());
  EXPECT_NE(spec_text.find(",sampled:4,"), std::string::npos) << spec_text;
  EXPECT_NE(spec_text.find(",fuzzy:4@paper,"), std::string::npos) << spec_text;
  // bench.md sets the default (fuzzy:1, no system named) against averaging four times its
  // parts (sampled:4); a named system (fuzzy:4@paper) is not the default and gets no line.
  std::ifstream spec_md(dir.path() / "specs" / "bench.md");
  std::string spec_md_text((std::istreambuf_iterator<char>(spec_md)), std::istreambuf_iterator<char>());
  EXPECT_NE(spec_md_text.find("against averaging four times its parts"), std::string::npos) << spec_md_text;
  EXPECT_NE(spec_md_text.find("| Elephant | rendered | fuzzy:1 | sampled:4 |"), std::string::npos) << spec_md_text;
  EXPECT_EQ(spec_md_text.find("| fuzzy:4@paper | sampled"), std::string::npos) << spec_md_text;
  const std::string bad = std::string(FSS_CLI) + " bench --models " + meshes.string() + " -o " +
                          (dir.path() / "bad").string() + " --techniques sampled:zero 2>/dev/null";
  const int bad_status = std::system(bad.c_str());
  EXPECT_TRUE(WIFEXITED(bad_status) && WEXITSTATUS(bad_status) == 2);
  std::ifstream md(dir / "bench.md");
  std::stringstream mds;
  mds << md.rdbuf();
  EXPECT_NE(mds.str().find("GL renderer"), std::string::npos);
  EXPECT_NE(mds.str().find("| Boboboy |"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "models"));
}

}  // namespace
}  // namespace fss
