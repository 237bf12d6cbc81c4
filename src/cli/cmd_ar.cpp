// fss ar SCENE -o OUT [--image F | --video F] [--intrinsics F] [--pose-out F]
// fss ar synth-video -o OUT.mp4 [--intrinsics-out F] [--truth-out F] [--frames N] ...
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "cli/render_job.h"
#include "fss/ar/ar.h"
#include "fss/ar/synthetic.h"
#include "fss/error.h"
#include "fss/prepare.h"
#include "fss/outputs/outputs.h"

namespace fss::cli {
namespace {

struct ArArgs {
  std::string scene, output, image, video, intrinsics, pose_out, env;
  bool redraw_shadows = false;
};

std::string clock_text(double s) {
  if (!(s >= 0) || s > 360000) return "--:--";
  const int t = static_cast<int>(s + 0.5);
  return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60)
                   : fmt::format("{}:{:02}", t / 60, t % 60);
}

// "[#########.........]  120/300 frames  24.1 fps  0:07 left", redrawn in place.
void draw_progress(int done, int total, double seconds) {
  const double fps = seconds > 0 ? done / seconds : 0.0;
  std::string bar;
  if (total > 0) {
    const int width = 30, filled = std::min(width, done * width / total);
    bar = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] ";
    const double left = fps > 0 ? (total - done) / fps : -1.0;
    std::fprintf(stderr, "\r%s%d/%d frames  %.1f fps  %s left ", bar.c_str(), done, total, fps,
                 clock_text(left).c_str());
  } else {
    std::fprintf(stderr, "\r%d frames  %.1f fps  %s ", done, fps, clock_text(seconds).c_str());
  }
  std::fflush(stderr);
}

void run(const ArArgs& a) {
  namespace fs = std::filesystem;
  check_output_path(a.output, "-o");
  if (!a.pose_out.empty()) check_output_path(a.pose_out, "--pose-out");
  if (!a.image.empty() && !a.video.empty())
    throw InputError("--image and --video: expected one of them, got both");
  ArJob job;
  job.scene = load_scene(a.scene);
  ArOptions& ar = job.scene.ar;
  if (!a.image.empty()) {
    ar.image = existing_file(a.image, "--image");
    ar.video.clear();
  }
  if (!a.video.empty()) {
    ar.video = existing_file(a.video, "--video");
    ar.image.clear();
  }
  if (!a.intrinsics.empty()) ar.intrinsics = existing_file(a.intrinsics, "--intrinsics");
  if (!a.env.empty()) {
    // The panorama's lights replace the scene's own; the photo stays the background. Its up
    // is the board's normal (scene +y) and its centre column looks along the board's columns
    // (scene +x); [environment] rotation_deg in the scene turns it (docs/ar.md).
    job.scene.lights.clear();
    job.scene.environment.image = existing_file(a.env, "--env");
    job.scene.environment.background = false;
  }
  job.output = a.output;
  job.pose_out = a.pose_out;
  job.redraw_shadows = a.redraw_shadows;
  const bool video = !ar.video.empty();
  if (video && fs::path(a.output).extension() != ".mp4")
    throw InputError(fmt::format("-o {}: a video is written as MP4, expected a .mp4 name", a.output));
  if (!video && !ar.image.empty()) check_output_name("-o", a.output, OutputKind::Composite);

  // An output that is an input or another output would be lost: refused before any work.
  check_outputs_apart({{"-o", a.output}, {"--pose-out", a.pose_out}}, scene_input_files(job.scene));

  const bool tty = ::isatty(STDERR_FILENO);
  if (tty) job.progress = draw_progress;
  // Ctrl-C, SIGTERM and SIGHUP end the run at once through main's handler: the temporary
  // MP4 is removed and an existing output stays as it was (exit 130, 143, 129).
  ArResult r;
  try {
    r = run_ar(job);
  } catch (...) {
    if (tty && video) std::fputc('\n', stderr);
    throw;
  }
  if (tty && video) std::fputc('\n', stderr);
  if (video) {
    spdlog::info("{} frames: {} tracked, {} with a kept pose, {} photo alone; codec {}", r.frames,
                 r.tracked, r.held, r.frames - r.tracked - r.held, r.codec);
    spdlog::info("{:.2f} frames per second ({:.1f} s); rendering {:.1f} ms a drawn frame; "
                 "shadow-map passes: {}{}",
                 r.seconds > 0 ? r.frames / r.seconds : 0.0, r.seconds,
                 r.drawn > 0 ? r.render_ms / r.drawn : 0.0, r.shadow_passes,
                 a.redraw_shadows ? " (--redraw-shadows)" : "");
  }
  else if (!r.poses.empty())
    spdlog::info("reprojection RMS {:.3f} px", r.poses.front().rms_px);
  std::cout << a.output << "\n";
}

}  // namespace

void add_ar_command(CLI::App& app) {
  auto a = std::make_shared<ArArgs>();
  CLI::App* cmd = app.add_subcommand(
      "ar", "composite a scene over a photo or video with a tracked chessboard/ArUco/ChArUco "
            "target (docs/ar.md)");
  cmd->add_option("scene", a->scene,
                  "scene file with an [ar] table (docs/ar.md)");
  cmd->add_option("-o,--output", a->output, "PNG or EXR (photo) or MP4 (video) to write");
  cmd->add_option("--image", a->image, "photo: overrides [ar] image");
  cmd->add_option("--video", a->video, "video: overrides [ar] video");
  cmd->add_option("--intrinsics", a->intrinsics, "OpenCV calibration file: overrides [ar] intrinsics");
  cmd->add_option("--pose-out", a->pose_out,
                  "write the per-frame pose (rvec, tvec, reprojection RMS) as JSON");
  cmd->add_option("--env", a->env,
                  "light the scene from an HDR panorama (.exr/.hdr, median cut; docs/lighting.md) "
                  "instead of its [[light]] tables");
  cmd->add_flag("--redraw-shadows", a->redraw_shadows,
                "video: re-render the shadow maps every frame (the paper's frame) instead of "
                "keeping them while only the camera moves; for comparing frame rates");

  auto s = std::make_shared<std::tuple<std::string, std::string, std::string, SyntheticVideo>>();
  CLI::App* synth = cmd->add_subcommand(
      "synth-video", "write the synthetic test video: a 9x6 chessboard (25 mm) seen by a moving "
                     "camera with known poses");
  synth->add_option("-o,--output", std::get<0>(*s), "MP4 to write")->required();
  synth->add_option("--intrinsics-out", std::get<1>(*s), "also write the camera as a calibration file");
  synth->add_option("--truth-out", std::get<2>(*s), "also write the true poses as JSON");
  synth->add_option("--frames", std::get<3>(*s).frames, "number of frames")->capture_default_str();
  synth->add_option("--fps", std::get<3>(*s).fps, "frames per second")->check(kFinite)->capture_default_str();
  synth->add_option("--still", std::get<3>(*s).still_frames, "first frames with a still camera")
      ->capture_default_str();
  synth->add_option("--hide-from", std::get<3>(*s).hide_from, "first frame with the board covered");
  synth->add_option("--hide-to", std::get<3>(*s).hide_to, "frame after the last covered one");
  synth->add_option("--noise", std::get<3>(*s).noise,
                    "sensor noise, standard deviation in 8-bit levels, new in every frame")
      ->check(kFinite)->check(CLI::Range(0.0, 64.0))->capture_default_str();
  synth->callback([s] {
    auto& [out, calib, truth, opt] = *s;
    // Bounded before anything is written: an infinite rate made the writer spin.
    if (opt.frames < 1 || opt.frames > kMaxVideoFrames)
      throw InputError(fmt::format("--frames {}: expected 1 to {}", opt.frames, kMaxVideoFrames));
    if (!(opt.fps > 0.0 && opt.fps <= 1000.0))
      throw InputError(fmt::format("--fps {}: expected a rate in (0, 1000] frames per second", opt.fps));
    if (opt.still_frames < 0)
      throw InputError(fmt::format("--still {}: expected 0 or more frames", opt.still_frames));
    if (std::filesystem::path(out).extension() != ".mp4")
      throw InputError(fmt::format("-o {}: expected a .mp4 name", out));
    check_output_path(out, "-o");
    if (!calib.empty()) check_output_path(calib, "--intrinsics-out");
    if (!truth.empty()) check_output_path(truth, "--truth-out");
    check_outputs_apart({{"-o", out}, {"--intrinsics-out", calib}, {"--truth-out", truth}}, {});
    std::string codec = write_synthetic_board_video(out, calib, truth, opt);
    spdlog::info("{}: {} frames, codec {}", out, opt.frames, codec);
    std::cout << out << "\n";
  });

  cmd->callback([a, synth] {
    if (synth->parsed()) return;
    if (a->scene.empty()) throw InputError("ar: expected a scene file (fss ar SCENE -o OUT)");
    if (a->output.empty()) throw InputError("ar: -o OUT is required");
    run(*a);
  });
}

}  // namespace fss::cli
