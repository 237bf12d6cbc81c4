// fss eval SCENE... [--techniques LIST] [--reference-samples N] [--reference-noise] [--frames N] -o DIR
// fss eval SCENE --video CLIP --truth TRUTH.json [--intrinsics K.yml] [--techniques LIST] -o DIR
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "fss/context.h"
#include "fss/error.h"
#include "fss/scene.h"
#include "fss/tools/eval.h"

namespace fss::cli {

namespace {

std::vector<std::string> split_list(const std::string& t) {
  std::vector<std::string> out;
  for (std::size_t start = 0; start <= t.size();) {
    std::size_t comma = t.find(',', start);
    if (comma == std::string::npos) comma = t.size();
    if (comma > start) out.push_back(t.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

// fss eval SCENE --video CLIP --truth TRUTH [--intrinsics K] [--techniques LIST] -o DIR
void run_temporal(const std::vector<std::string>& scenes, const std::string& video,
                  const std::string& truth, const std::string& intrinsics,
                  const std::string& techniques, bool techniques_set, const std::string& out) {
  if (scenes.size() != 1)
    throw InputError(fmt::format("--video: expected one AR scene, got {}", scenes.size()));
  if (truth.empty()) throw InputError("--video: --truth TRUTH.json is required (fss ar synth-video --truth-out)");
  TemporalOptions o;
  o.scene = load_scene(scenes[0]);
  o.video = existing_file(video, "--video");
  o.truth = existing_file(truth, "--truth");
  if (!intrinsics.empty()) o.scene.ar.intrinsics = existing_file(intrinsics, "--intrinsics");
  if (techniques_set) o.techniques = split_list(techniques);
  for (auto& spec : o.techniques) parse_technique_spec(spec);  // fail before any work
  o.out = out;
  HeadlessContext context;
  spdlog::info("GL: {}", context.description());
  const TemporalResult r = run_temporal_eval(o);
  std::cout << fmt::format("jitter raw {:.4f} px, smoothed {:.4f} px; {} techniques: {}/temporal.md, {}/temporal.csv\n",
                           r.raw.rms_px, r.smoothed.rms_px, r.rows.size(), out, out);
}

}  // namespace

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
  auto* techniques_set = cmd->add_option("--techniques", *techniques,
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
                "score a frame after camera-only changes (maps reused, shadow caches read: the "
                "camera pans onto the view over three frames) instead of the first");
  cmd->add_flag("--no-plots", [opt](std::int64_t) { opt->plots = false; }, "skip the gnuplot plots");
  auto video = std::make_shared<std::string>(), truth = std::make_shared<std::string>(),
       intrinsics = std::make_shared<std::string>();
  cmd->add_option("--video", *video,
                  "temporal stability instead: pose jitter and shadow flicker on this clip's still "
                  "stretch, for one AR scene (docs/ar.md)");
  cmd->add_option("--truth", *truth, "with --video: the clip's true poses (fss ar synth-video --truth-out)");
  cmd->add_option("--intrinsics", *intrinsics, "with --video: the clip's calibration file");
  cmd->add_option("-o,--output,--out", *out,
                  "output folder (created; the reference cache lives in OUT/cache; --out: older name)")
      ->required();
  cmd->callback([=] {
    if (!video->empty()) {
      run_temporal(*scenes, *video, *truth, *intrinsics, *techniques, techniques_set->count() > 0, *out);
      return;
    }
    if (!truth->empty() || !intrinsics->empty())
      throw InputError("--truth and --intrinsics go with --video");
    if (lod->count() > 0) opt->shadow_lod = *lod_texels;
    for (auto& s : *scenes) opt->scenes.emplace_back(s);
    opt->techniques = split_list(*techniques);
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
