// fss bench: the paper's Table 1 (FPS per model at 1280x720 with 16 light parts) for the
// hard, sampled and fuzzy techniques; prints a table and writes bench.csv and bench.md.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "fss/tools/bench.h"
#include "fss/context.h"
#include "fss/error.h"
#include "fss/io.h"
#include "fss/outputs/progress.h"

namespace fss::cli {

namespace {

struct BenchArgs {
  BenchOptions options;
  std::string models, out = "out/bench", techniques = "hard,sampled,fuzzy@paper,fuzzy", only;
  std::string maps = "rendered,reused";
};

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = std::min(s.find(',', start), s.size());
    if (end > start) out.push_back(s.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "the paper's Table 1: FPS per model and technique (a benchmark, not a test)");
  cmd->add_option("--models", a->models, "folder with CGAL's meshes (default: <data>/meshes)");
  cmd->add_option("--width", a->options.width, "image width, pixels")->capture_default_str();
  cmd->add_option("--height", a->options.height, "image height, pixels")->capture_default_str();
  cmd->add_option("--parts", a->options.parts, "light parts n")->capture_default_str();
  cmd->add_option("--frames", a->options.frames, "timed frames per model and technique")
      ->capture_default_str();
  cmd->add_option("--warmup", a->options.warmup, "untimed frames before them")->capture_default_str();
  cmd->add_option("--techniques", a->techniques, "comma-separated techniques, NAME[:PARTS][@FIS] as in fss eval (e.g. sampled:64,fuzzy:4,fuzzy@paper)")->capture_default_str();
  cmd->add_option("-o,--output,--out", a->out,
                  "folder for bench.csv, bench.md and the built models (--out: older name)")
      ->capture_default_str();
  cmd->add_option("--scale-counts", a->options.scale_counts,
                  "multiply the paper's triangle counts (e.g. 0.01 for a smoke test)")
      ->check(kFinite)
      ->capture_default_str();
  cmd->add_option("--shadow-map-size", a->options.shadow_map_size, "side of each shadow map, texels")
      ->capture_default_str();
  cmd->add_option("--only", a->only, "comma-separated model names (default: all five)");
  cmd->add_option("--maps", a->maps,
                  "row kinds: rendered (shadow maps re-rendered every frame, the paper's frame), "
                  "reused (kept while only the camera moves), or both")
      ->capture_default_str();
  cmd->add_flag("--images", a->options.images, "also write <model>-<technique>.png");
  cmd->callback([a] {
    namespace fs = std::filesystem;
    BenchOptions o = a->options;
    o.models_dir = a->models.empty() ? fs::path(data_dir()) / "meshes" : fs::path(a->models);
    o.out_dir = a->out;
    o.techniques = split_commas(a->techniques);
    o.only = split_commas(a->only);
    o.maps = split_commas(a->maps);
    if (!fs::is_directory(o.models_dir))
      throw InputError(fmt::format("--models {}: not a folder (CGAL's meshes, package "
                                   "libcgal-demo; run scripts/setup.sh)",
                                   o.models_dir.string()));
    if (fs::exists(o.out_dir) && !fs::is_directory(o.out_dir))
      throw InputError(fmt::format("-o {}: exists and is not a folder", o.out_dir.string()));
    // Built models and results must not land among the source meshes they are made from.
    check_outputs_apart({{"-o", o.out_dir}}, {{"--models folder", o.models_dir}});
    // The folder is created by run_bench once every option is checked (with the models in it).

    HeadlessContext context;
    spdlog::info("GL: {}", context.description());
    // One bar over every frame of every model and technique, labelled with the current one;
    // run_bench reports the total with its first call.
    std::optional<ProgressBar> bar;
    int shown = 0;
    BenchReport rep = run_bench(o, [&](int done, int total, const std::string& what) {
      if (!bar) bar.emplace("bench", static_cast<std::size_t>(total));
      bar->set_label("bench " + what);
      if (done > shown) bar->advance(static_cast<std::size_t>(done - shown));
      shown = std::max(shown, done);
    });
    if (bar) {
      bar->set_label("bench");
      bar->finish();
    }
    rep.command = fmt::format(
        "fss bench --width {} --height {} --parts {} --frames {} --warmup {} --techniques {} "
        "--maps {} --scale-counts {}{}",
        o.width, o.height, o.parts, o.frames, o.warmup, fmt::join(o.techniques, ","),
        fmt::join(o.maps, ","), o.scale_counts, o.only.empty() ? "" : " --only " + a->only);
    write_file_atomic(o.out_dir / "bench.csv", bench_csv(rep));
    write_file_atomic(o.out_dir / "bench.md", bench_markdown(rep));
    std::cout << bench_table(rep);
    std::cout << (o.out_dir / "bench.csv").string() << "\n" << (o.out_dir / "bench.md").string() << "\n";
  });
}

}  // namespace fss::cli
