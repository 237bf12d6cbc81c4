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
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "scene,technique,parts,rmse,penumbra_rmse,max_error,ssim,gpu_ms,"
            "receiver_rmse,receiver_penumbra_rmse,object_rmse,object_penumbra_rmse,shadow_ms,main_ms,"
            "far_max_error,receiver_far_max_error");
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
  // Again with the reference's noise: the first reference is reused, a second seed rendered.
  ASSERT_EQ(std::system((cmd.substr(0, cmd.size() - 5) + " --reference-noise 2>&1").c_str()), 0);
  EXPECT_EQ(fs::last_write_time(cached), stamp);  // reused, not re-rendered
  EXPECT_TRUE(fs::exists(out / "cache" / "tiny-reference-16-seed2.bin"));
  const std::string noise = test::slurp(out / "reference_noise.csv");
  EXPECT_EQ(noise.rfind("scene,reference_samples,penumbra_noise,", 0), 0u) << noise;
  EXPECT_NE(noise.find("\ntiny,16,"), std::string::npos) << noise;
  for (auto& e : fs::directory_iterator(out))     // no temporaries left behind
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

// A shipped analytic scene made small for a test: w x h pixels, 1024² maps.
Scene small_analytic(const char* name, int w, int h) {
  Scene scene = load_scene(fs::path(FSS_SOURCE_DIR) / "scenes/eval" / name);
  scene.render.width = w;
  scene.render.height = h;
  scene.render.shadow_map_size = 1024;
  return scene;
}

TEST(Eval, AnalyticSceneTellsSampledPartCountsApartOnTheReceiver) {
  // The shipped analytic scene with two occluders (a sphere and a box on the plane under a
  // 0.8 m light), made small: 96x72 pixels, 1024² maps, 400 reference rays.
  test::gl_context();
  const Scene scene = small_analytic("analytic_overlap.toml", 96, 72);
  const Frame ref = render_reference(scene, {.samples = 400, .seed = 1, .progress = false});
  ASSERT_EQ(ref.receiver.size(), ref.mask.size());
  for (std::size_t i = 0; i < ref.mask.size(); ++i)
    ASSERT_TRUE(!ref.receiver[i] || ref.mask[i]) << "receiver pixel " << i << " outside the mask";
  ShadowMetrics m[2];
  const int parts[2] = {16, 64};
  for (int k = 0; k < 2; ++k) {
    Scene s = scene;
    s.render.technique = "sampled";
    s.render.parts = parts[k];
    m[k] = compare_shadow(ref, Renderer(s).render());
    std::printf("sampled:%d: receiver penumbra RMSE %.4f (%zu px), object %.4f (%zu px)\n", parts[k],
                m[k].receiver.penumbra_rmse, m[k].receiver.penumbra_pixels, m[k].object.penumbra_rmse,
                m[k].object.penumbra_pixels);
    // Every pixel is counted once: on the receiver or on an object.
    EXPECT_EQ(m[k].receiver.pixels + m[k].object.pixels, m[k].pixels);
    EXPECT_EQ(m[k].receiver.penumbra_pixels + m[k].object.penumbra_pixels, m[k].penumbra_pixels);
    EXPECT_GT(m[k].receiver.penumbra_pixels, 100u);
    EXPECT_GT(m[k].object.pixels, 100u);
    // ... so the squared errors add up to the whole's.
    auto sq = [](double r, std::size_t n) { return r * r * double(n); };
    EXPECT_NEAR(sq(m[k].receiver.rmse, m[k].receiver.pixels) + sq(m[k].object.rmse, m[k].object.pixels),
                sq(m[k].rmse, m[k].pixels), 1e-6 * sq(m[k].rmse, m[k].pixels) + 1e-12);
    EXPECT_NEAR(sq(m[k].receiver.penumbra_rmse, m[k].receiver.penumbra_pixels) +
                    sq(m[k].object.penumbra_rmse, m[k].object.penumbra_pixels),
                sq(m[k].penumbra_rmse, m[k].penumbra_pixels), 1e-6 * sq(m[k].penumbra_rmse, m[k].penumbra_pixels) + 1e-12);
  }
  // Four times the parts: the sampling error of a straight edge falls roughly with the number
  // of parts along it (x2 here); the receiver's penumbra shows it (measured 0.030 -> 0.012,
  // x0.39; the reference's own noise at 400 rays is about 0.003). The objects' error hardly
  // moves (0.092 -> 0.086): it is not the light's sampling, which is why it is apart.
  EXPECT_LT(m[1].receiver.penumbra_rmse, 0.6 * m[0].receiver.penumbra_rmse);

  // The same 16 parts, each filtered over its own sub-light's penumbra (the smooth_visibility
  // feature, rendered as 1 - smooth_visibility by fis/smooth-visibility.fll): the filtered
  // maps tile the convolution with the whole light, so the banding between the parts' edges
  // that sampled:16 shows goes (measured 0.030 -> 0.0122, x0.40; sampled:64 is 0.0117, and
  // on the objects, whose curved self-shadowing a per-part PCSS estimate fits less well, it is
  // a little worse: 0.092 -> 0.099).
  Scene s = scene;
  s.render.technique = "fuzzy";
  s.render.parts = 16;
  s.render.technique_options.set("fis", (fs::path(FSS_SOURCE_DIR) / "fis/smooth-visibility.fll").string());
  const ShadowMetrics smooth = compare_shadow(ref, Renderer(s).render());
  std::printf("smooth_visibility:16: receiver penumbra RMSE %.4f, object %.4f\n",
              smooth.receiver.penumbra_rmse, smooth.object.penumbra_rmse);
  EXPECT_LT(smooth.receiver.penumbra_rmse, 0.55 * m[0].receiver.penumbra_rmse);
}

TEST(Eval, DefaultFuzzyBeatsAveragingFourTimesItsParts) {
  // docs/evaluation.md's claim on a small copy of a shipped analytic scene (a sphere floating
  // 0.5 m over the plane under a 0.3 m light; 128x96 pixels, 1024² maps, 1024 reference rays):
  // technique = "fuzzy" with its defaults (fis smooth-16 for 16 parts, smooth-4 for 4) is at
  // least as accurate on the receiver's penumbra as plain averaging of four times as many maps.
  // Measured: fuzzy:16 0.0062 against sampled:64 0.0105; fuzzy:4 0.0124 against sampled:16
  // 0.0299; the paper's system with 16 parts 0.093. The reference's noise at 1024 rays is
  // about 0.002, well under the margins.
  test::gl_context();
  const Scene scene = small_analytic("analytic_sphere_small_light.toml", 128, 96);
  const Frame ref = render_reference(scene, {.samples = 1024, .seed = 1, .progress = false});
  double far_default = 0.0;  // the default's largest error away from the penumbra
  auto error = [&](const std::string& technique, int parts, const char* fis = nullptr) {
    Scene s = scene;
    s.render.technique = technique;
    s.render.parts = parts;
    if (fis) s.render.technique_options.set("fis", fis);
    const ShadowMetrics m = compare_shadow(ref, Renderer(s).render());
    std::printf("%s:%d%s%s: receiver penumbra RMSE %.4f, largest error 2 px from the penumbra %.4f\n",
                technique.c_str(), parts, fis ? "@" : "", fis ? fis : "", m.receiver.penumbra_rmse,
                m.receiver.far_max_error);
    if (technique == "fuzzy" && !fis) far_default = std::max(far_default, m.receiver.far_max_error);
    return m.receiver.penumbra_rmse;
  };
  const double s16 = error("sampled", 16), s64 = error("sampled", 64);
  const double f4 = error("fuzzy", 4), f16 = error("fuzzy", 16), paper = error("fuzzy", 16, "paper");
  // More than 32 parts: smooth_visibility takes its parts 32 at a time (one mask of the parts
  // whose search and filter still run, src/fuzzy/features.cpp), so 40 parts go through two
  // rounds of its loops. Measured 0.0037, under fuzzy:16's 0.0065.
  const double f40 = error("fuzzy", 40);
  // Lit stays lit and umbra umbra: on the ground, 2 pixels away from the reference's penumbra
  // no error reaches 0.02.
  EXPECT_LE(far_default, 0.02);
  EXPECT_LT(s64, 0.5 * s16);  // the scene tells the part counts apart
  EXPECT_LE(f16, s64);
  EXPECT_LE(f40, f16);
  EXPECT_LE(f4, s16);
  EXPECT_GT(paper, s16);      // the paper's system, kept for reproducing it, does not
  EXPECT_EQ(FuzzyTechniqueOptions::default_system(4), "smooth-4");
  EXPECT_EQ(FuzzyTechniqueOptions::default_system(16), "smooth-16");
  EXPECT_EQ(FuzzyTechniqueOptions::default_system(64), "smooth-16");
}

TEST(Eval, JitteredPartsFilterOverTheirOwnCells) {
  // A jittered part lies anywhere in its cell of the light, but the sub-light whose penumbra
  // smooth_visibility filters over is the cell: its search and filter are centred on the
  // cell's centre (LightPart::sub_light_offset), not on the part. Centred on the part, the
  // filters of neighbouring parts overlapped and left gaps, and reached past the light's edge:
  // lit ground darkened 2 pixels away from the penumbra. A small copy of the shipped
  // analytic_sphere_wide_light (a 1.2 m light, so the cells are wide), 96x72, 1024² maps.
  test::gl_context();
  const Scene scene = small_analytic("analytic_sphere_wide_light.toml", 96, 72);
  const Frame ref = render_reference(scene, {.samples = 400, .seed = 1, .progress = false});
  auto metrics = [&](int parts, bool jittered) {
    Scene s = scene;
    s.render.technique = "fuzzy";
    s.render.parts = parts;
    for (Light& l : s.lights) l.pattern = jittered ? Light::Pattern::Jittered : Light::Pattern::Grid;
    const ShadowMetrics m = compare_shadow(ref, Renderer(s).render());
    std::printf("fuzzy:%d %s: receiver penumbra RMSE %.4f, largest error 2 px from the penumbra %.4f\n",
                parts, jittered ? "jittered" : "grid", m.receiver.penumbra_rmse, m.receiver.far_max_error);
    return m;
  };
  const ShadowMetrics grid16 = metrics(16, false), jit16 = metrics(16, true), jit4 = metrics(4, true);
  // Measured: 16 parts, grid 0.0082, jittered 0.0098 (0.0305 centred on the parts); 4
  // jittered parts 0.057 (0.114). The largest error away from the penumbra is 0.000 at this
  // size either way; at the shipped 320x240 with 2048² maps centring on the parts gave up
  // to 0.095 (docs/fuzzy-system.md, "Jittered parts").
  EXPECT_LT(jit16.receiver.penumbra_rmse, 1.6 * grid16.receiver.penumbra_rmse);
  EXPECT_LE(jit16.receiver.far_max_error, 0.02);
  EXPECT_LE(jit4.receiver.far_max_error, 0.02);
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
