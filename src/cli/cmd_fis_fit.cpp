// fss fis fit TRAIN... --held-out SCENE... -o OUT.fll [--start FLL] [--reference-samples N]
//             [--parts 16] [--max-evals N] [--cache DIR]
#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "cli/render_job.h"
#include "fss/tools/fit.h"
#include "fss/context.h"
#include "fss/error.h"
#include "fss/fuzzy.h"
#include "fss/tools/eval.h"
#include "fss/io.h"
#include "fss/lights.h"
#include "fss/scene.h"

namespace fss::cli {
namespace fs = std::filesystem;

namespace {
struct FitJob {
  std::vector<std::string> train, held_out;
  std::string output, start, cache = "out/fit-cache";
  std::string start_spec;  // --start as the renderer's fis key: a shipped name or an absolute path
  int reference_samples = 0, parts = 16, max_evals = 300;
};

FitSceneOptions fit_scene_options(const FitJob& job) {
  FitSceneOptions o;
  o.parts = job.parts;
  if (job.reference_samples > 0) o.reference_samples = job.reference_samples;
  o.cache = job.cache;
  o.fis = job.start_spec;
  return o;
}

}  // namespace

void add_fis_fit_command(CLI::App& fis) {
  auto job = std::make_shared<FitJob>();
  CLI::App* cmd = fis.add_subcommand(
      "fit", "fit the membership functions to the ray-traced reference (NLopt BOBYQA)");
  cmd->add_option("train", job->train, "training scenes (TOML)")->required();
  cmd->add_option("--held-out", job->held_out, "scenes kept out of the fit, to report its error on");
  cmd->add_option("-o,--output", job->output, "fitted system (FLL) to write")->required();
  cmd->add_option("--start", job->start, "system to start from: a shipped name (paper, smooth-16, ...) or a file (default: paper)");
  cmd->add_option("--reference-samples", job->reference_samples, "reference rays per area light (default: the scene's)");
  cmd->add_option("--parts", job->parts, "light parts n of the fuzzy technique")->capture_default_str();
  cmd->add_option("--max-evals", job->max_evals, "objective evaluations")->capture_default_str();
  cmd->add_option("--cache", job->cache, "folder of cached references")->capture_default_str();
  cmd->callback([job] {
    check_output_path(job->output, "-o");
    if (job->parts <= 0 || job->parts > kMaxLightParts)
      throw InputError(fmt::format("--parts {}: expected 1 to {}", job->parts, kMaxLightParts));
    if (job->max_evals <= 0 || job->max_evals > 100000)
      throw InputError(fmt::format("--max-evals {}: expected 1 to 100000", job->max_evals));
    if (job->reference_samples < 0 || job->reference_samples > kMaxReferenceSamples)  // 0: the scene's
      throw InputError(fmt::format("--reference-samples {}: expected 1 to {}", job->reference_samples,
                                   kMaxReferenceSamples));
    // A shipped name or a file, as for the fis key.
    auto load_start = [&] {
      return job->start.empty()                  ? FuzzySystem::paper()
             : is_shipped_system_name(job->start) ? FuzzySystem::shipped(job->start)
                                                  : FuzzySystem::load(job->start);
    };
    FuzzySystem system = load_start();
    FuzzySystem paper = load_start();
    job->start_spec = job->start.empty() ? "paper" : fis_value_from_command_line(job->start);
    require_fit_features(system);  // before any rendering
    // Every scene is read once before anything is created or rendered.
    for (auto& f : job->train) load_scene(f);
    for (auto& f : job->held_out) load_scene(f);
    {
      std::vector<std::pair<std::string, fs::path>> inputs;
      for (auto& f : job->train) inputs.emplace_back("training scene", f);
      for (auto& f : job->held_out) inputs.emplace_back("held-out scene", f);
      if (!job->start.empty() && !is_shipped_system_name(job->start)) inputs.emplace_back("--start system", job->start);
      check_outputs_apart({{"-o", job->output}}, inputs);
      if (fs::exists(job->cache) && !fs::is_directory(job->cache))
        throw InputError(fmt::format("--cache {}: exists and is not a folder", job->cache));
    }
    fs::create_directories(job->cache);
    HeadlessContext context;
    std::vector<FitScene> train, test;
    std::vector<Frame> train64, test64;
    for (auto& f : job->train) {
      train64.emplace_back();
      train.push_back(make_fit_scene(f, fit_scene_options(*job), &train64.back()));
    }
    for (auto& f : job->held_out) {
      test64.emplace_back();
      test.push_back(make_fit_scene(f, fit_scene_options(*job), &test64.back()));
    }
    FitOptions o;
    o.max_evaluations = job->max_evals;
    FitResult r = fit_fuzzy_system(system, train, o);

    std::string fll = fmt::format(
        "# Fitted by `fss fis fit` ({}, {} evaluations) to the ray-traced reference of: {}.\n"
        "# Mean receiver penumbra RMSE on those scenes (fuzzy, {} parts): {:.5f} -> {:.5f}.\n"
        "# Held out: {}. See docs/evaluation.md.\n",
        r.algorithm, r.evaluations, fmt::join(job->train, ", "), job->parts, r.initial_objective,
        r.final_objective, job->held_out.empty() ? std::string("none") : fmt::format("{}", fmt::join(job->held_out, ", ")));
    fll += system.to_fll();
    write_file_atomic(job->output, fll);

    std::cout << fmt::format("{}: {} evaluations, train mean receiver penumbra RMSE {:.5f} -> {:.5f}\n",
                             r.algorithm, r.evaluations, r.initial_objective, r.final_objective);
    std::cout << fmt::format("receiver penumbra RMSE, {} parts  start    fitted   sampled:{}  sampled:{}\n",
                             job->parts, job->parts, 4 * job->parts);
    auto report = [&](const char* set, std::vector<FitScene>& scenes, std::vector<Frame>& s64) {
      double sums[4] = {0, 0, 0, 0};
      for (std::size_t i = 0; i < scenes.size(); ++i) {
        const FitComparison cmp = compare_fit(paper, system, scenes[i], s64[i]);
        const double a = cmp.start, b = cmp.fitted, c = cmp.sampled_n, d = cmp.sampled_4n;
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
