// fss live SCENE [--camera N | --video F | --image F] [--intrinsics F] [--frames N] [--screenshot F]
//               [--events F] [--no-panel]
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "cli/render_job.h"
#include "fss/error.h"
#include "fss/outputs/outputs.h"
#include "live/live.h"

namespace fss::cli {

void add_live_command(CLI::App& app) {
  struct Args {
    std::string scene, camera, video, image, intrinsics, screenshot, events;
    long frames = 0;
    bool no_panel = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "live", "the tracked AR composite in a window, from a camera or a video played as if "
              "live, with a panel to switch techniques, move the light and place the object "
              "(docs/live.md)");
  cmd->add_option("scene", a->scene, "scene file with an [ar] table (docs/ar.md)");
  cmd->add_option("--camera", a->camera, "camera device: an index (0) or a path (/dev/video0)");
  cmd->add_option("--video", a->video, "video file played as if live (overrides [ar] video)");
  cmd->add_option("--image", a->image, "a photo shown as every frame (overrides [ar] image)");
  cmd->add_option("--intrinsics", a->intrinsics, "OpenCV calibration file: overrides [ar] intrinsics");
  cmd->add_option("--frames", a->frames,
                  "draw exactly N frames, none skipped, then stop (for screenshots and tests)");
  cmd->add_option("--screenshot", a->screenshot, "PNG of what the window showed at the end");
  cmd->add_option("--events", a->events,
                  "scripted input: lines \"FRAME click X Y\" or \"FRAME key NAME\" (docs/live.md)");
  cmd->add_flag("--no-panel", a->no_panel, "the picture alone, no panel beside it");
  cmd->callback([a] {
    if (a->scene.empty()) throw InputError("live: expected a scene file (fss live SCENE --video F)");
    live::LiveOptions o;
    o.scene = load_scene(a->scene);
    if (!a->camera.empty() + !a->video.empty() + !a->image.empty() > 1)
      throw InputError("--camera, --video and --image: expected one of them");
    if (!a->video.empty()) o.video = existing_file(a->video, "--video");
    if (!a->image.empty()) o.image = existing_file(a->image, "--image");
    o.camera = a->camera;
    if (o.camera.empty() && o.video.empty() && o.image.empty()) {
      o.video = o.scene.ar.video;
      o.image = o.scene.ar.image;
    }
    if (o.camera.empty() && o.video.empty() && o.image.empty())
      throw InputError(fmt::format("{}: no input: pass --camera N, --video FILE or --image PHOTO "
                                   "(or set [ar] video or image)", a->scene));
    if (!a->intrinsics.empty()) o.scene.ar.intrinsics = existing_file(a->intrinsics, "--intrinsics");
    if (a->frames < 0 || a->frames > 100000)
      throw InputError(fmt::format("--frames {}: expected 1 to 100000 (0: until the window closes)", a->frames));
    o.frames = a->frames;
    if (!a->screenshot.empty()) {
      check_output_name("--screenshot", a->screenshot, OutputKind::Composite);
      check_output_path(a->screenshot, "--screenshot");
      check_outputs_apart({{"--screenshot", a->screenshot}}, scene_input_files(o.scene));
      o.screenshot = a->screenshot;
    }
    if (!a->events.empty()) o.events = live::read_events(existing_file(a->events, "--events"));
    o.panel = !a->no_panel;
    const live::LiveResult r = live::run_live(o);
    // A summary that scripts and tests read, one "key value" a line.
    std::cout << fmt::format("frames {}\ntracked {}\nheld {}\ntechnique {}\nshadow_passes {}\n"
                             "technique_builds {}\nmesh_uploads {}\nplacements {}\n",
                             r.frames, r.tracked, r.held, r.technique, r.shadow_passes,
                             r.technique_builds, r.mesh_uploads, r.placements);
  });
}

}  // namespace fss::cli
