// fss fis eval FILE VISIBILITY DISTANCE [THIRD] | fss fis plot FILE -o OUT.png
#include <algorithm>
#include <cmath>
#include <iostream>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/render_job.h"
#include "fss/error.h"
#include "fss/features.h"
#include "fss/fuzzy.h"
#include "fss/tools/plot.h"

namespace fss::cli {

namespace {
// A shipped name (paper, smooth-16, ...; "builtin" is paper's older name) names a
// compiled-in fis/<name>.fll; anything else is a file.
FuzzySystem load_system(const std::string& file) {
  if (file == "builtin") return FuzzySystem::paper();
  const auto names = FuzzySystem::shipped_names();
  if (std::find(names.begin(), names.end(), file) != names.end()) return FuzzySystem::shipped(file);
  return FuzzySystem::load(file);
}

void check_unit(double x, const char* what) {
  if (!std::isfinite(x) || x < 0.0 || x > 1.0)
    throw InputError(fmt::format("{} {}: expected a number in [0, 1]", what, x));
}
}  // namespace

void add_fis_commands(CLI::App& app) {
  CLI::App* fis = app.add_subcommand("fis", "evaluate and plot fuzzy inference systems");
  fis->require_subcommand(1);

  struct EvalArgs {
    std::string file;
    std::vector<double> values;
  };
  auto ea = std::make_shared<EvalArgs>();
  CLI::App* eval = fis->add_subcommand("eval", "evaluate a system (FLL, FIS or FCL) at one input");
  eval->add_option("file", ea->file, "fuzzy system file, or a shipped name (paper, paper-minmax, fitted, smooth-16, smooth-4, ...)")->required();
  eval->add_option("values", ea->values,
                   "one value in [0, 1] per input, in the order visibility, distance, then the "
                   "system's other features (docs/fuzzy-system.md)")
      ->check(kFinite)
      ->required();
  eval->callback([ea] {
    FuzzySystem sys = load_system(ea->file);
    std::string names;
    for (std::size_t f : sys.features()) names += (names.empty() ? "" : ", ") + std::string(features()[f].name);
    if (ea->values.size() != static_cast<std::size_t>(sys.dimensions()))
      throw InputError(fmt::format("{}: expected {} values ({}), got {}", ea->file, sys.dimensions(),
                                   names, ea->values.size()));
    for (std::size_t k = 0; k < ea->values.size(); ++k)
      check_unit(ea->values[k], std::string(features()[sys.features()[k]].name).c_str());
    double s = sys.evaluate(ea->values);
    double raw = sys.evaluate_raw(ea->values);
    const char* region = s <= 0.0 ? "lit" : s >= 1.0 ? "umbra" : "penumbra";
    std::cout << fmt::format("shadow {:.6f}\nraw {:.6f}\nregion {}\n", s, raw, region);
  });

  struct PlotArgs {
    std::string file, output;
    int table = 128;
  };
  auto pa = std::make_shared<PlotArgs>();
  CLI::App* plot = fis->add_subcommand("plot", "draw the membership functions and control surface");
  plot->add_option("file", pa->file, "fuzzy system file, or a shipped name (paper, paper-minmax, fitted, smooth-16, smooth-4, ...)")->required();
  plot->add_option("-o,--output", pa->output, "PNG to write")->required();
  plot->add_option("--resolution", pa->table, "control-surface grid side")->check(CLI::Range(8, 1024));
  plot->callback([pa] {
    check_output_path(pa->output, "-o");
    FuzzySystem sys = load_system(pa->file);
    if (!is_shipped_system_name(pa->file)) check_outputs_apart({{"-o", pa->output}}, {{"fuzzy system", pa->file}});
    plot_fuzzy_system(sys, pa->output, pa->table);
    std::cout << pa->output << "\n";
  });
  add_fis_fit_command(*fis);
}

}  // namespace fss::cli
