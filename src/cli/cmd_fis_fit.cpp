// fss fis fit TRAIN... --held-out SCENE... -o OUT.fll [--start FLL] [--reference-samples N]
//             [--parts 16] [--max-evals N] [--cache DIR]
#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "cli/render_job.h"
#include "fss/ar/environment.h"
#include "fss/tools/fit.h"
#include "fss/context.h"
#include "fss/error.h"
#include "fss/tools/eval.h"
#include "fss/io.h"

namespace fss::cli {
namespace fs = std::filesystem;

namespace {
struct FitJob {
  std::vector<std::string> train, held_out;
  std::string output, start, cache = "out/fit-cache";
  int reference_samples = 0, parts = 16, max_evals = 300;
};

FitScene prepare(const std::string& file, const FitJob& job, Frame* sampled64) {
  Scene scene = load_scene(file);
  FitScene s;
  s.name = scene.file.stem().string();
  const int rs = job.reference_samples > 0 ? job.reference_samples : scene.render.reference_samples;
  s.reference = cached_reference(scene, rs, job.cache);
  Scene g = scene;
  g.render.technique = "fuzzy";
  g.render.parts = job.parts;
  s.gpu = Renderer(prepare_scene_with_environment(g)).render();
  if (sampled64) {
    g.render.technique = "sampled";
    g.render.parts = 4 * job.parts;
    *sampled64 = Renderer(prepare_scene_with_environment(g)).render();
  }
  return s;
}
}  // namespace

void add_fis_fit_command(CLI::App& fis) {
  auto job = std::make_shared<FitJob>();
  CLI::App* cmd = fis.add_subcommand(
      "fit", "fit the membership functions to the ray-traced reference (NLopt BOBYQA)");
  cmd->add_option("train", job->train, "training scenes (TOML)")->required();
  cmd->add_option("--held-out", job->held_out, "scenes kept out of the fit, to report its error on");
  cmd->add_option("-o,--output", job->output, "fitted system (FLL) to write")->required();
  cmd->add_option("--start", job->start, "system to start from (default: fis/paper.fll)");
  cmd->add_option("--reference-samples", job->reference_samples, "reference rays per area light (default: the scene's)");
  cmd->add_option("--parts", job->parts, "light parts n of the fuzzy technique")->capture_default_str();
  cmd->add_option("--max-evals", job->max_evals, "objective evaluations")->capture_default_str();
  cmd->add_option("--cache", job->cache, "folder of cached references")->capture_default_str();
  cmd->callback([job] {
    check_output_path(job->output, "-o");
    if (job->parts <= 0 || job->max_evals <= 0)
      throw InputError("--parts and --max-evals: expected positive numbers");
    FuzzySystem system = job->start.empty() ? FuzzySystem::paper() : FuzzySystem::load(job->start);
    FuzzySystem paper = job->start.empty() ? FuzzySystem::paper() : FuzzySystem::load(job->start);
    fs::create_directories(job->cache);
    HeadlessContext context;
    std::vector<FitScene> train, test;
    std::vector<Frame> train64, test64;
    for (auto& f : job->train) {
      train64.emplace_back();
      train.push_back(prepare(f, *job, &train64.back()));
    }
    for (auto& f : job->held_out) {
      test64.emplace_back();
      test.push_back(prepare(f, *job, &test64.back()));
    }
    FitOptions o;
    o.max_evaluations = job->max_evals;
    FitResult r = fit_fuzzy_system(system, train, o);

    std::string fll = fmt::format(
        "# Fitted by `fss fis fit` ({}, {} evaluations) to the ray-traced reference of: {}.\n"
        "# Mean penumbra RMSE on those scenes (fuzzy, {} parts): {:.5f} -> {:.5f}.\n"
        "# Held out: {}. See docs/evaluation.md.\n",
        r.algorithm, r.evaluations, fmt::join(job->train, ", "), job->parts, r.initial_objective,
        r.final_objective, job->held_out.empty() ? std::string("none") : fmt::format("{}", fmt::join(job->held_out, ", ")));
    fll += system.to_fll();
    write_file_atomic(job->output, fll);

    std::cout << fmt::format("{}: {} evaluations, train mean penumbra RMSE {:.5f} -> {:.5f}\n",
                             r.algorithm, r.evaluations, r.initial_objective, r.final_objective);
    std::cout << fmt::format("penumbra RMSE, {} parts           start    fitted   sampled:{}  sampled:{}\n",
                             job->parts, job->parts, 4 * job->parts);
    auto report = [&](const char* set, std::vector<FitScene>& scenes, std::vector<Frame>& s64) {
      double sums[4] = {0, 0, 0, 0};
      for (std::size_t i = 0; i < scenes.size(); ++i) {
        const int table = 129;
        double a = fuzzy_penumbra_rmse(paper, scenes[i], table);
        double b = fuzzy_penumbra_rmse(system, scenes[i], table);
        // sampled:n from the same render: shadow = 1 - visibility.
        std::vector<float> sampled(scenes[i].gpu.visibility.size());
        for (std::size_t k = 0; k < sampled.size(); ++k)
          sampled[k] = scenes[i].gpu.mask[k] ? 1.0f - scenes[i].gpu.visibility[k] : 0.0f;
        double c = compare_shadow(scenes[i].reference, sampled).penumbra_rmse;
        double d = compare_shadow(scenes[i].reference, s64[i]).penumbra_rmse;
        std::cout << fmt::format("  {:5} {:22} {:.5f}  {:.5f}  {:.5f}     {:.5f}\n", set, scenes[i].name, a, b, c, d);
        sums[0] += a; sums[1] += b; sums[2] += c; sums[3] += d;
      }
      if (!scenes.empty())
        std::cout << fmt::format("  {:5} {:22} {:.5f}  {:.5f}  {:.5f}     {:.5f}\n", set, "mean",
                                 sums[0] / scenes.size(), sums[1] / scenes.size(),
                                 sums[2] / scenes.size(), sums[3] / scenes.size());
    };
    report("train", train, train64);
    report("held", test, test64);
    std::cout << job->output << "\n";
  });
}

}  // namespace fss::cli
