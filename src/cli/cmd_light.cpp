// fss light estimate ENV.(exr|hdr) [-o lights.toml] [--count K] [--levels L] [--parts N]:
// median-cut light estimation from an equirectangular HDR panorama (fss/environment.h,
// docs/lighting.md).
#include <iostream>

#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/render_job.h"
#include "fss/ar/environment.h"
#include "fss/error.h"
#include "fss/io.h"
#include "fss/lights.h"

namespace fss::cli {

void add_light_commands(CLI::App& app) {
  CLI::App* light = app.add_subcommand("light", "lights from real environments");
  light->require_subcommand(1);
  struct Args {
    std::string env, output;
    LightEstimateOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = light->add_subcommand(
      "estimate", "median-cut light estimate of an equirectangular HDR panorama: [[light]] tables");
  cmd->add_option("env", args->env, "equirectangular panorama (.exr or .hdr)")->required();
  cmd->add_option("-o,--output", args->output, "TOML file to write (default: standard output)");
  cmd->add_option("--count", args->options.count, "at most this many lights, strongest first")
      ->capture_default_str();
  cmd->add_option("--levels", args->options.levels, "median-cut rounds (2^levels regions)")
      ->capture_default_str();
  cmd->add_option("--parts,--samples", args->options.parts,
                  "parts n of each light written out (--samples: older name)")
      ->capture_default_str();
  cmd->add_option("--rotation", args->options.rotation_deg,
                  "turn the panorama about +y, degrees")->check(kFinite)->capture_default_str();
  cmd->callback([args] {
    const auto& o = args->options;
    if (o.count < 1 || o.count > 4096) throw InputError(fmt::format("--count {}: expected 1 to 4096", o.count));
    if (o.levels < 0 || o.levels > 16)
      throw InputError(fmt::format("--levels {}: expected 0 to 16", o.levels));
    if (o.parts < 1 || o.parts > kMaxLightParts)
      throw InputError(fmt::format("--parts/--samples {}: expected 1 to {} parts", o.parts, kMaxLightParts));
    if (!args->output.empty()) {
      check_output_path(args->output, "-o");
      check_outputs_apart({{"-o", args->output}}, {{"panorama", args->env}});
    }
    const LightEstimate est = estimate_lights(load_environment(args->env), o);
    const std::string text = estimate_to_toml(est, args->env, o.parts);
    if (args->output.empty())
      std::cout << text;
    else
      write_file_atomic(args->output, text);
  });
}

}  // namespace fss::cli
