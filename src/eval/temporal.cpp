// Temporal stability on a video with known poses (fss/tools/eval.h, run_temporal_eval):
// pose jitter of a projected board corner and shadow flicker per technique, on the clip's
// still stretch, where neither the true image of the board nor the true shadow changes.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>

#include "ar/photo_compositor.h"
#include "fss/ar/ar.h"
#include "fss/ar/environment.h"
#include "fss/error.h"
#include "fss/fuzzy.h"
#include "fss/io.h"
#include "fss/outputs/progress.h"
#include "fss/renderer.h"
#include "fss/tools/eval.h"

namespace fss {
namespace {

struct Pose {
  glm::dvec3 rvec{0.0}, tvec{0.0};
  bool found = false;
};

// The "rvec" and "tvec" of every frame of `fss ar synth-video --truth-out`, in order.
std::vector<Pose> read_truth(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}: cannot read the true poses", file.string()));
  std::vector<Pose> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find("\"frame\":") == std::string::npos) continue;
    Pose p;
    auto vec = [&](const char* key, glm::dvec3& v) {
      const std::string k = fmt::format("\"{}\": [", key);
      const std::size_t at = line.find(k);
      if (at == std::string::npos ||
          std::sscanf(line.c_str() + at + k.size(), "%lf, %lf, %lf", &v.x, &v.y, &v.z) != 3)
        throw InputError(fmt::format("{}:{}: expected \"{}\": [x, y, z] (fss ar synth-video --truth-out)",
                                     file.string(), n, key));
    };
    vec("rvec", p.rvec);
    vec("tvec", p.tvec);
    p.found = true;
    out.push_back(p);
  }
  if (out.empty()) throw InputError(fmt::format("{}: no frames (fss ar synth-video --truth-out)", file.string()));
  return out;
}

PoseJitter jitter(const std::vector<cv::Point2d>& uv, const cv::Point2d& truth) {
  PoseJitter j;
  if (uv.empty()) return j;
  cv::Point2d mean(0, 0);
  for (const auto& p : uv) mean += p;
  mean *= 1.0 / uv.size();
  double ss = 0.0, step = 0.0;
  for (std::size_t i = 0; i < uv.size(); ++i) {
    ss += (uv[i] - mean).dot(uv[i] - mean);
    if (i > 0) step += cv::norm(uv[i] - uv[i - 1]);
  }
  j.rms_px = std::sqrt(ss / uv.size());
  j.step_px = uv.size() > 1 ? step / (uv.size() - 1) : 0.0;
  j.bias_px = cv::norm(mean - truth);
  return j;
}

void write_report(const TemporalOptions& o, const TemporalResult& r, const std::string& corner) {
  std::string md = fmt::format(
      "# Temporal stability: {}\n\nClip {} (true poses {}), still stretch frames {}..{} ({} frames).\n\n"
      "## Pose jitter of the projected corner {} (pixels)\n\n"
      "| pose | RMS about its mean | mean frame-to-frame step | mean off the truth |\n|---|---|---|---|\n"
      "| raw (solvePnP) | {:.4f} | {:.4f} | {:.4f} |\n| smoothed (One-Euro, [ar.smoothing]) | {:.4f} | {:.4f} | {:.4f} |\n\n"
      "## Shadow flicker: mean |shadow(t) - shadow(t-1)| over receiver pixels\n\n"
      "| technique | true pose | raw pose | smoothed pose | receiver pixels |\n|---|---|---|---|---|\n",
      o.scene.file.string(), o.video.string(), o.truth.string(), r.still_from, r.still_to - 1,
      r.still_to - r.still_from, corner, r.raw.rms_px, r.raw.step_px, r.raw.bias_px, r.smoothed.rms_px,
      r.smoothed.step_px, r.smoothed.bias_px);
  std::string csv = "technique,flicker_true,flicker_raw,flicker_smoothed,pixels,jitter_raw_px,jitter_smoothed_px\n";
  const TemporalRow* best = nullptr;
  for (const TemporalRow& row : r.rows) {
    md += fmt::format("| {} | {:.3g} | {:.3g} | {:.3g} | {} |\n", row.technique, row.flicker_true,
                      row.flicker_raw, row.flicker_smoothed, row.pixels);
    csv += fmt::format("{},{:.8g},{:.8g},{:.8g},{},{:.8g},{:.8g}\n", row.technique, row.flicker_true,
                       row.flicker_raw, row.flicker_smoothed, row.pixels, r.raw.rms_px, r.smoothed.rms_px);
    if (!best || row.flicker_smoothed < best->flicker_smoothed) best = &row;
  }
  if (best) md += fmt::format("\nLeast flicker with the smoothed pose: **{}**.\n", best->technique);
  std::filesystem::create_directories(o.out);
  write_file_atomic(o.out / "temporal.md", md);
  write_file_atomic(o.out / "temporal.csv", csv);
}

}  // namespace

TemporalResult run_temporal_eval(const TemporalOptions& o) {
  if (!o.scene.ar.present)
    throw InputError(fmt::format("{}: --video needs an AR scene (an [ar] table, docs/ar.md)",
                                 o.scene.file.string()));
  std::vector<TechniqueSpec> specs;
  for (const auto& t : o.techniques) specs.push_back(parse_technique_spec(t));
  const std::vector<Pose> truth = read_truth(o.truth);

  // The clip, whole (the filter needs every frame before the still stretch).
  const std::string name = o.video.string();
  cv::VideoCapture cap(name, cv::CAP_FFMPEG);
  if (!cap.isOpened()) throw InputError(fmt::format("{}: cannot decode video", name));
  std::vector<cv::Mat> frames;
  for (cv::Mat f; cap.read(f) && !f.empty();) {
    frames.push_back(f.clone());
    if (frames.size() > truth.size())
      throw InputError(fmt::format("{}: more frames than the {} of {}", name, truth.size(), o.truth.string()));
  }
  if (frames.size() != truth.size())
    throw InputError(fmt::format("{}: {} frames, {} has {}", name, frames.size(), o.truth.string(), truth.size()));
  double fps = cap.get(cv::CAP_PROP_FPS);
  if (!(fps > 0 && fps < 1000)) fps = 30.0;
  const int W = frames[0].cols, H = frames[0].rows;

  TemporalResult result;
  // The longest run of frames with one true pose.
  for (std::size_t i = 0; i < truth.size();) {
    std::size_t j = i + 1;
    while (j < truth.size() && truth[j].rvec == truth[i].rvec && truth[j].tvec == truth[i].tvec) ++j;
    if (static_cast<int>(j - i) > result.still_to - result.still_from) {
      result.still_from = static_cast<int>(i);
      result.still_to = static_cast<int>(j);
    }
    i = j;
  }
  if (result.still_to - result.still_from < 3)
    throw InputError(fmt::format("{}: no still stretch of 3 frames or more (fss ar synth-video --still N)",
                                 o.truth.string()));

  const Intrinsics k = ar_intrinsics(o.scene.ar, W, H);
  // One detection a frame: the raw pose is its own solvePnP measurement (none where the target
  // is not found), the smoothed one what fss ar draws with.
  VideoPoseTracker tracker(o.scene.ar, k);
  std::vector<Pose> raw_pose(frames.size()), smooth_pose(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FramePose p = tracker.next(frames[i].ptr<std::uint8_t>(), W, H, 3, i / fps, static_cast<long>(i));
    raw_pose[i] = {p.measured.rvec, p.measured.tvec, p.measured.found};
    smooth_pose[i] = {p.rvec, p.tvec, p.state != FramePose::State::Lost};
  }

  // Jitter of the board's far outer corner, projected with the lens.
  const TargetGeometry g = target_geometry(o.scene.ar.target);
  const std::vector<cv::Point3d> corner{{g.max.x, g.max.y, 0.0}};
  const cv::Mat K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const cv::Mat D(k.distortion, true);
  auto project = [&](const Pose& p) {
    std::vector<cv::Point2d> uv;
    cv::projectPoints(corner, cv::Vec3d(p.rvec.x, p.rvec.y, p.rvec.z), cv::Vec3d(p.tvec.x, p.tvec.y, p.tvec.z), K,
                      D, uv);
    return uv[0];
  };
  const cv::Point2d true_uv = project(truth[result.still_from]);
  std::vector<cv::Point2d> uv_raw, uv_smooth;
  for (int i = result.still_from; i < result.still_to; ++i) {
    if (raw_pose[i].found) uv_raw.push_back(project(raw_pose[i]));
    if (smooth_pose[i].found) uv_smooth.push_back(project(smooth_pose[i]));
  }
  if (uv_raw.size() < 3)
    throw InputError(fmt::format("{}: the target was found in {} of the {} still frames; expected 3 or more",
                                 name, uv_raw.size(), result.still_to - result.still_from));
  result.raw = jitter(uv_raw, true_uv);
  result.smoothed = jitter(uv_smooth, true_uv);

  // Flicker: each technique drawn along the still stretch with the true, raw and smoothed pose.
  const PhotoCompositor photo(k, W, H, o.scene.ar.undistort, name);
  Scene base = ar_scene(o.scene, photo.camera(), photo.width(), photo.height());
  base.render.msaa = 1;  // AOVs of one surface per pixel
  const PreparedScene prepared = prepare_scene_with_environment(base);
  const int n = result.still_to - result.still_from;
  ProgressBar bar("temporal stability", specs.size() * 3 * n, ::isatty(STDERR_FILENO));
  for (const TechniqueSpec& spec : specs) {
    PreparedScene p = prepared;
    Scene& s = p.scene;
    s.render.technique = spec.name;
    if (spec.parts > 0) s.render.parts = spec.parts;
    if (!spec.fis.empty()) s.render.technique_options.set("fis", fis_value_from_command_line(spec.fis));
    bar.set_label("temporal stability: " + spec.label);
    Renderer renderer(std::move(p));
    TemporalRow row;
    row.technique = spec.label;
    std::size_t pixel_sum = 0, pairs_all = 0;
    for (int mode = 0; mode < 3; ++mode) {
      const std::vector<Pose>& poses = mode == 0 ? truth : mode == 1 ? raw_pose : smooth_pose;
      std::vector<float> prev;
      std::vector<std::uint8_t> prev_receiver;
      double sum = 0.0;
      std::size_t count = 0;
      for (int i = result.still_from; i < result.still_to; ++i) {
        bar.advance();
        if (!poses[i].found) {
          prev.clear();
          continue;
        }
        renderer.set_camera(ar_camera(s.camera, photo.camera(), poses[i].rvec, poses[i].tvec));
        // The first frame after the maps were drawn runs the technique everywhere, the next
        // ones read the shadow cache (render.shadow_cache): measured from the second on, as a
        // video shows them.
        if (i == result.still_from) renderer.render();
        const Frame f = renderer.render();
        std::vector<std::uint8_t> receiver(f.mask.size());
        for (std::size_t q = 0; q < receiver.size(); ++q) receiver[q] = f.mask[q] && f.transmittance[q] > 0;
        if (!prev.empty()) {
          std::size_t c = 0;
          for (std::size_t q = 0; q < receiver.size(); ++q)
            if (receiver[q] && prev_receiver[q]) {
              sum += std::abs(f.shadow[q] - prev[q]);
              ++c;
            }
          count += c;
          if (mode == 2) {
            pixel_sum += c;
            ++pairs_all;
          }
        }
        prev = f.shadow;
        prev_receiver = std::move(receiver);
      }
      const double flicker = count ? sum / count : 0.0;
      (mode == 0 ? row.flicker_true : mode == 1 ? row.flicker_raw : row.flicker_smoothed) = flicker;
    }
    row.pixels = pairs_all ? pixel_sum / pairs_all : 0;
    result.rows.push_back(row);
  }
  bar.finish();
  write_report(o, result, fmt::format("({:.4g}, {:.4g}) m of the board", g.max.x, g.max.y));
  return result;
}

}  // namespace fss
