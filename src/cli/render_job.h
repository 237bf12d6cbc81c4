#pragma once
// One render from the command line: load, check every output before any work, render
// headless, write all outputs atomically, report.
#include "fss/io.h"  // check_output_path, check_outputs_apart
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fss/scene.h"

namespace fss::cli {

struct RenderJob {
  std::string scene_file;             // TOML file; empty when `scene` is given directly
  std::optional<Scene> scene;         // used instead of scene_file when set
  std::string output;                 // composite, .png or .exr (fss/outputs/outputs.h)
  std::vector<std::pair<std::string, std::string>> aovs;  // name, file (.png or .exr)
  std::string technique;              // override, empty = the scene's
  int parts = 0;                      // light parts n, override when > 0
  std::string fis;                    // [render] fis override (a shipped name or a file), or empty
  bool print_stats = false;
};

void run_render_job(const RenderJob& job);

}  // namespace fss::cli
