// fss eval SCENE... [--techniques LIST] [--reference-samples N] [--reference-noise] [--frames N] -o DIR
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "fss/context.h"
#include "fss/error.h"
#include "fss/tools/eval.h"

namespace fss::cli {

void add_eval_command(CLI::App& app) {
  auto opt = std::make_shared<EvalOptions>();
  auto scenes = std::make_shared<std::vector<std::string>>();
  auto techniques = std::make_shared<std::string>("hard,pcf,pcss,sampled:16,sampled:64,fuzzy:16");
  auto out = std::make_shared<std::string>();
  auto ref_samples = std::make_shared<int>(0);
  auto lod_texels = std::make_shared<float>(0.0f);
  CLI::App* cmd = app.add_subcommand(
      "eval", "measure techniques against the ray-traced reference: results.csv/.md, heat maps, plots");
  cmd->add_option("scenes", *scenes, "scene files (TOML)")->required();
  cmd->add_option("--techniques", *techniques,
                  "comma-separated NAME[:PARTS][@FIS], e.g. hard,pcf,pcss,sampled:16,fuzzy:16@fis/fitted.fll")
      ->capture_default_str();
  auto* rs = cmd->add_option("--reference-samples", *ref_samples,
                             "rays per area light of the reference (default: each scene's reference_samples)");
  cmd->add_option("--frames", opt->frames, "timed frames per technique (median)")->capture_default_str();
  cmd->add_flag("--reference-noise", opt->reference_noise,
                "also render each reference with a second seed and report its noise (reference_noise.csv)");
  auto* lod = cmd->add_option("--shadow-lod", *lod_texels,
                              "override every scene's render.shadow_lod (texels, 0 = full casters) "
                              "for the GPU techniques")
                  ->check(CLI::Range(0.0f, 8.0f));
  cmd->add_flag("--reused", opt->reused,
                "score the frame after a camera-only change (maps reused, shadow cache read) "
                "instead of the first");
  cmd->add_flag("--no-plots", [opt](std::int64_t) { opt->plots = false; }, "skip the gnuplot plots");
  cmd->add_option("-o,--output,--out", *out,
                  "output folder (created; the reference cache lives in OUT/cache; --out: older name)")
      ->required();
  cmd->callback([=] {
    if (lod->count() > 0) opt->shadow_lod = *lod_texels;
    for (auto& s : *scenes) opt->scenes.emplace_back(s);
    opt->techniques.clear();
    std::string t = *techniques;
    for (std::size_t start = 0; start <= t.size();) {
      std::size_t comma = t.find(',', start);
      if (comma == std::string::npos) comma = t.size();
      if (comma > start) opt->techniques.push_back(t.substr(start, comma - start));
      start = comma + 1;
    }
    for (auto& spec : opt->techniques) parse_technique_spec(spec);  // fail before any work
    if (rs->count()) {
      if (*ref_samples <= 0)
        throw InputError(fmt::format("--reference-samples {}: expected a positive number", *ref_samples));
      opt->reference_samples = *ref_samples;
    }
    opt->out = *out;
    HeadlessContext context;
    spdlog::info("GL: {}", context.description());
    auto rows = run_eval(*opt);
    std::cout << fmt::format("{} rows: {}/results.csv, {}/results.md\n", rows.size(), *out, *out);
  });
}

}  // namespace fss::cli
