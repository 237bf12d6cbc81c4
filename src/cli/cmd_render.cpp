// fss render SCENE -o OUT.png|OUT.exr [--aov NAME=FILE]... [--technique T] [--parts N] [--stats]
#include <fmt/format.h>

#include "cli/commands.h"
#include "cli/render_job.h"
#include "fss/error.h"

namespace fss::cli {

void add_render_command(CLI::App& app) {
  auto job = std::make_shared<RenderJob>();
  auto aovs = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand("render", "render a scene file to a composite and AOVs (PNG or EXR, by extension)");
  cmd->add_option("scene", job->scene_file, "scene file (TOML, see docs/scene-format.md)")->required();
  cmd->add_option("-o,--output", job->output, "composite to write: .png (8-bit sRGB) or .exr (linear float RGB)")->required();
  cmd->add_option("--aov", *aovs,
                  "NAME=FILE: also write an output variable (shadow, visibility, distance, "
                  "region, mask); FILE .png (16-bit grey; region, mask 8-bit) or .exr (float)");
  cmd->add_option("--technique", job->technique, "override [render] technique");
  cmd->add_option("--fis", job->fis, "override [render] fis: a shipped system (paper, smooth-16, ...) or a file");
  auto* parts = cmd->add_option("--parts,--samples", job->parts,
                                "override every light's number of parts n (--samples: older name)");
  cmd->add_flag("--stats", job->print_stats, "print GPU pass times, triangles and shadow-map memory");
  cmd->callback([job, aovs, parts] {
    for (const auto& a : *aovs) {
      auto eq = a.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == a.size())
        throw InputError(fmt::format("--aov {}: expected NAME=FILE", a));
      job->aovs.emplace_back(a.substr(0, eq), a.substr(eq + 1));
    }
    if (parts->count() && job->parts <= 0)
      throw InputError(fmt::format("--parts/--samples {}: expected a positive number of parts", job->parts));
    run_render_job(*job);
  });
}

}  // namespace fss::cli
