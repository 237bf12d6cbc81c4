// `fss ar`: a photo or a video in, the scene composited over it out.
//
// Lens distortion: the pose is solved on the detected (distorted) corners with the
// calibration's distortion coefficients, so rvec/tvec compare with calibrateCamera's. By
// default the photo is kept: the scene is rendered with the pinhole model over a slightly
// larger field and warped into the photo's distorted image (ar/distorted_overlay.h), so that
// wherever nothing virtual is drawn and no shadow falls the output is the photo's bytes.
// With `undistort = true` the photo is undistorted instead (cv::initUndistortRectifyMap with
// newCameraMatrix = K) and the scene rendered over it with K.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>

#include "ar/photo_compositor.h"
#include "ar/photo.h"
#include "ar/video_io.h"
#include "fss/ar/environment.h"
#include "fss/ar/ar.h"
#include "fss/context.h"
#include "fss/error.h"
#include "fss/outputs/outputs.h"
#include "fss/image.h"
#include "fss/io.h"
#include "fss/renderer.h"

namespace fss {
namespace {

std::string target_name(const ArTarget& t) {
  switch (t.type) {
    case ArTarget::Type::Chessboard:
      return fmt::format("{}x{} chessboard (inner corners)", t.cols, t.rows);
    case ArTarget::Type::Aruco:
      return fmt::format("{}x{} ArUco board ({})", t.cols, t.rows, t.dictionary);
    case ArTarget::Type::Charuco:
      return fmt::format("{}x{} ChArUco board ({})", t.cols, t.rows, t.dictionary);
  }
  return "target";
}

// A BGR8 picture written as fss writes a composite (PNG or EXR by the name, atomically).
void write_bgr(const cv::Mat& bgr, const std::filesystem::path& path) {
  Frame f;
  f.width = bgr.cols;
  f.height = bgr.rows;
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  f.composite.assign(rgb.data, rgb.data + rgb.total() * 3);
  write_composite(f, path);
}

std::string vec_json(const glm::dvec3& v) {
  return fmt::format("[{:.9g}, {:.9g}, {:.9g}]", v.x, v.y, v.z);
}

struct FrameRecord {
  PoseMeasurement m;
  std::string state;             // "tracked", "held", "lost"
  glm::dvec3 rvec{0.0}, tvec{0.0};  // the pose rendered with (smoothed or held)
};

void write_pose_json(const std::filesystem::path& path, const std::string& input,
                     const Intrinsics& k, const std::vector<FrameRecord>& frames, double fps) {
  std::string s = "{\n";
  s += fmt::format("  \"input\": \"{}\",\n", input);
  s += "  \"convention\": \"OpenCV: board points (x along the inner-corner columns, y along the "
       "rows, z = 0, origin at the first corner, metres) to the camera frame (x right, y down, "
       "z forward)\",\n";
  s += fmt::format("  \"camera_matrix\": [{:.9g}, 0, {:.9g}, 0, {:.9g}, {:.9g}, 0, 0, 1],\n",
                   k.fx, k.cx, k.fy, k.cy);
  s += fmt::format("  \"intrinsics_source\": \"{}\",\n", k.source);
  if (fps > 0) s += fmt::format("  \"fps\": {:.9g},\n", fps);
  s += "  \"frames\": [\n";
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FrameRecord& f = frames[i];
    s += fmt::format("    {{\"frame\": {}, \"found\": {}, \"state\": \"{}\"", i,
                     f.m.found ? "true" : "false", f.state);
    if (f.m.found)
      s += fmt::format(", \"rvec\": {}, \"tvec\": {}, \"reprojection_rms_px\": {:.6g}, "
                       "\"points\": {}, \"detector\": \"{}\"",
                       vec_json(f.m.rvec), vec_json(f.m.tvec), f.m.rms_px, f.m.points,
                       f.m.detector);
    if (f.state != "lost")
      s += fmt::format(", \"rendered_rvec\": {}, \"rendered_tvec\": {}", vec_json(f.rvec),
                       vec_json(f.tvec));
    s += i + 1 < frames.size() ? "},\n" : "}\n";
  }
  s += "  ]\n}\n";
  write_file_atomic(path, s);
}

// Tracking needs a photo of some size (OpenCV's detectors assert on a 1x1 image), and the
// renderer one within the image limits (fss/image.h).
constexpr int kMinArSide = 32;
void check_ar_frame_size(const std::string& name, int w, int h) {
  if (w < kMinArSide || h < kMinArSide)
    throw InputError(fmt::format("{}: {}x{} pixels; expected at least {}x{} to track a board in", name, w,
                                 h, kMinArSide, kMinArSide));
  check_image_dimensions(name, w, h);
}

ArResult run_image(const ArJob& job) {
  const ArOptions& ar = job.scene.ar;
  const std::string name = ar.image.string();
  cv::Mat bgr = read_photo_bgr(ar.image);
  check_ar_frame_size(name, bgr.cols, bgr.rows);
  const Intrinsics k = ar_intrinsics(ar, bgr.cols, bgr.rows);
  Tracker tracker(ar.target, k);
  PoseMeasurement m = tracker.track(bgr.ptr<std::uint8_t>(), bgr.cols, bgr.rows, 3);
  if (!m.found)
    throw InputError(fmt::format("{}: no {} found; nothing written", name, target_name(ar.target)));
  spdlog::info("{}: {} corners by {}, reprojection RMS {:.3f} px", name, m.points, m.detector,
               m.rms_px);

  const PhotoCompositor photo(k, bgr.cols, bgr.rows, ar.undistort, name);
  HeadlessContext context;
  spdlog::info("GL: {}", context.description());
  Scene scene = ar_scene(job.scene, photo.camera(), photo.width(), photo.height());
  Renderer renderer(prepare_scene_with_environment(scene));
  photo.attach(renderer);
  renderer.set_camera(ar_camera(scene.camera, photo.camera(), m.rvec, m.tvec));
  photo.set_photo(renderer, bgr);
  write_bgr(photo.compose(renderer.render(), bgr), job.output);
  if (!job.pose_out.empty())
    write_pose_json(job.pose_out, name, k, {FrameRecord{m, "tracked", m.rvec, m.tvec}}, 0.0);
  ArResult r;
  r.frames = 1;
  r.tracked = 1;
  r.poses.push_back(m);
  return r;
}

ArResult run_video(const ArJob& job) {
  const ArOptions& ar = job.scene.ar;
  const std::string name = ar.video.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(ar.video, ec))
    throw InputError(fmt::format("{}: video not found", name));
  cv::VideoCapture cap(name, cv::CAP_FFMPEG);
  cv::Mat bgr;
  if (!cap.isOpened() || !cap.read(bgr) || bgr.empty())
    throw InputError(fmt::format("{}: cannot decode video (not a video FFmpeg can read)", name));
  const int W = bgr.cols, H = bgr.rows;
  check_ar_frame_size(name, W, H);
  double fps = cap.get(cv::CAP_PROP_FPS);
  if (!(fps > 0 && fps < 1000)) {
    spdlog::warn("{}: the file gives no usable frame rate ({}); writing at 30 fps", name, fps);
    fps = 30.0;
  }
  const double count = cap.get(cv::CAP_PROP_FRAME_COUNT);
  if (count > kMaxVideoFrames)
    throw InputError(fmt::format("{}: {:.0f} frames; at most {} frames are read (docs/reliability.md)",
                                 name, count, kMaxVideoFrames));
  const int total = count > 0 ? static_cast<int>(count) : 0;
  const Intrinsics k = ar_intrinsics(ar, W, H);
  VideoPoseTracker poses(ar, k);  // an unusable target is refused before any output
  const PhotoCompositor photo(k, W, H, ar.undistort, name);

  HeadlessContext context;
  spdlog::info("GL: {}", context.description());
  Scene scene = ar_scene(job.scene, photo.camera(), photo.width(), photo.height());
  Renderer renderer(prepare_scene_with_environment(scene));
  photo.attach(renderer);

  VideoEncoder encoder(job.output, fps, W, H);
  spdlog::info("{}: {}x{} at {:.3g} fps, {} frames; encoding with {}", name, W, H, fps, total,
               encoder.codec());
  std::vector<FrameRecord> records;
  ArResult result;
  result.codec = encoder.codec();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0;; ++i) {
    if (i > 0 && !cap.read(bgr)) break;
    if (bgr.empty()) break;
    if (i >= kMaxVideoFrames)  // a stream whose header gave no count
      throw InputError(fmt::format("{}: more than {} frames; at most {} frames are read "
                                   "(docs/reliability.md)", name, kMaxVideoFrames, kMaxVideoFrames));
    if (bgr.cols != W || bgr.rows != H)
      throw InputError(fmt::format("{}: frame {} is {}x{}, the first was {}x{}", name, i, bgr.cols,
                                   bgr.rows, W, H));
    const FramePose pose = poses.next(bgr.ptr<std::uint8_t>(), W, H, 3, i / fps, i);
    FrameRecord rec{pose.measured, pose.state_name(), pose.rvec, pose.tvec};
    if (pose.state == FramePose::State::Tracked) ++result.tracked;
    if (pose.state == FramePose::State::Held) ++result.held;
    cv::Mat out_bgr;
    if (rec.state == "lost") {
      out_bgr = photo.photo_alone(bgr);
    } else {
      renderer.set_camera(ar_camera(scene.camera, photo.camera(), pose.rvec, pose.tvec));
      photo.set_photo(renderer, bgr);
      if (job.redraw_shadows) renderer.invalidate_shadows();
      const auto r0 = std::chrono::steady_clock::now();
      const Frame f = renderer.render();
      result.render_ms +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - r0).count();
      ++result.drawn;
      out_bgr = photo.compose(f, bgr);
    }
    encoder.write(out_bgr);
    result.poses.push_back(rec.m);
    records.push_back(std::move(rec));
    ++result.frames;
    if (job.progress) {
      const double s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      job.progress(result.frames, total, s);
    }
    if (job.stop && job.stop->load()) {
      result.interrupted = true;
      break;
    }
  }
  encoder.finish();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.shadow_passes = renderer.stats().shadow_passes;
  if (!job.pose_out.empty()) write_pose_json(job.pose_out, name, k, records, fps);
  return result;
}

}  // namespace

ArResult run_ar(const ArJob& job) {
  const ArOptions& ar = job.scene.ar;
  if (!ar.image.empty() && !ar.video.empty())
    throw InputError("ar: expected an image or a video, got both");
  if (ar.image.empty() && ar.video.empty())
    throw InputError(fmt::format("{}: [ar] has no image or video (or pass --image/--video)",
                                 job.scene.file.string()));
  return ar.image.empty() ? run_video(job) : run_image(job);
}

}  // namespace fss
