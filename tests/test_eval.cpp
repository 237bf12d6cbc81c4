// `fss eval` and `fss fis fit` smoke runs on a tiny scene, and the fit's objective dropping.
#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

#include "fss/tools/fit.h"
#include "fss/tools/eval.h"
#include "fss/tools/reference.h"
#include "test_util.h"

namespace fss {
namespace {
namespace fs = std::filesystem;

const char* kTinyScene = R"(
[render]
width = 64
height = 48
shadow_map_size = 256
reference_samples = 16

[camera]
position = [0.0, 1.5, 2.2]
target = [0.0, 0.15, 0.0]

[receiver]
size = [3.0, 3.0]

[[object]]
shape = "sphere"
radius = 0.25
position = [0.0, 0.45, 0.0]

[[light]]
type = "rect"
center = [0.4, 1.6, 0.2]
size = [0.8, 0.8]
samples = 4
)";

TEST(Eval, CliSmokeRunWritesEveryOutputAndReusesTheReference) {
  test::TempDir dir("fss_test_eval");
  std::ofstream(dir / "tiny.toml") << kTinyScene;
  const fs::path out = dir / "out";
  const std::string cmd = std::string(FSS_CLI) + " eval " + (dir / "tiny.toml").string() +
                          " --techniques hard,pcf,pcss,sampled:4,fuzzy:4 --frames 2 -o " +
                          out.string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string csv = test::slurp(out / "results.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "scene,technique,parts,rmse,penumbra_rmse,max_error,ssim,gpu_ms");
  int lines = 0;
  for (char c : csv) lines += c == '\n';
  EXPECT_EQ(lines, 6);
  EXPECT_NE(csv.find("tiny,sampled:4,4,"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "results.md"));
  for (const char* t : {"hard", "pcf", "pcss", "sampled_4", "fuzzy_4"})
    EXPECT_TRUE(fs::exists(out / ("tiny-" + std::string(t) + "-error.png"))) << t;
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0)
    EXPECT_TRUE(fs::exists(out / "tiny-quality-time.png"));
  const fs::path cached = out / "cache" / "tiny-reference-16.bin";
  ASSERT_TRUE(fs::exists(cached));
  const auto stamp = fs::last_write_time(cached);
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(fs::last_write_time(cached), stamp);  // reused, not re-rendered
  for (auto& e : fs::directory_iterator(out))     // no temporaries left behind
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(Eval, FitReducesThePenumbraError) {
  test::gl_context();
  Scene s = test::sphere_over_plane(64, 0.5f, 0.25f, 1.0f, 16, "fuzzy");
  s.render.shadow_map_size = 256;
  FitScene f;
  f.name = "sphere";
  f.reference = render_reference(s, {.samples = 64, .seed = 1, .progress = false});
  f.gpu = Renderer(s).render();
  FuzzySystem fis = FuzzySystem::paper();
  FitOptions o;
  o.max_evaluations = 25;
  o.table_size = 33;
  o.progress = false;
  FitResult r = fit_fuzzy_system(fis, {f}, o);
  std::printf("fit: %.5f -> %.5f in %d evaluations\n", r.initial_objective, r.final_objective, r.evaluations);
  EXPECT_LE(r.evaluations, 26);
  EXPECT_LT(r.final_objective, 0.95 * r.initial_objective);
  // The fitted system is valid and keeps its exact ends.
  EXPECT_NEAR(fis.evaluate(1.0, 0.5), 0.0, 1e-9);
  EXPECT_NEAR(fis.evaluate(0.0, 0.5), 1.0, 1e-9);
  FuzzySystem again = FuzzySystem::parse(fis.to_fll(), "fll", "fitted");
  EXPECT_NEAR(again.evaluate(0.5, 0.5), fis.evaluate(0.5, 0.5), 1e-6);
}

}  // namespace
}  // namespace fss
