#pragma once
// AR on real input (docs/ar.md): a photo or video -> target detection (chessboard, ArUco,
// ChArUco) -> camera pose by solvePnP -> (video) One-Euro smoothing -> the scene's camera ->
// render over the undistorted photo.
//
// Frames. The *board frame* is OpenCV's: x along the inner-corner columns, y along the rows,
// z = 0 on the board (z points into the board, away from the camera that sees it), origin at
// the first corner, metres. rvec/tvec take board points to the camera frame (x right, y down,
// z forward), exactly as calibrateCamera's extrinsics. The *scene frame* (y up) is fixed to
// it:  scene x = board x,  scene y = -board z (out of the board, towards the camera),
// scene z = board y, so scene = kSceneFromBoard * board, a proper rotation (det +1).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "fss/scene.h"

namespace fss {

// A pinhole camera with OpenCV's distortion model.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
  std::vector<double> distortion;         // k1 k2 p1 p2 [k3 [k4 k5 k6 [...]]]; empty = none
  int width = 0, height = 0;              // the image size they belong to (0 = unknown)
  std::string source;                     // the file, or "default"
};

// OpenCV's calibration file (YAML/XML/JSON from cv::FileStorage): camera_matrix (3x3),
// distortion_coefficients (optional), image_width/image_height (optional). Throws InputError
// naming the file for a missing, unparsable or implausible file.
Intrinsics load_intrinsics(const std::filesystem::path& file);
// The default without a calibration: fx = fy = max(width, height) (a 53 degree horizontal
// field of view for a landscape image), principal point at the centre ((w-1)/2, (h-1)/2), no
// distortion.
Intrinsics default_intrinsics(int width, int height);
// The intrinsics for an image of `width` x `height`: scaled when the calibration was made at
// another size with the same aspect ratio; InputError when the aspect ratio differs.
Intrinsics fit_intrinsics(const Intrinsics& k, int width, int height);

// Rotation taking board-frame coordinates to scene-frame coordinates (see the top).
glm::dmat3 scene_from_board();

// The board's points in the board frame (metres), as the pose uses them; for a chessboard the
// inner corners row by row, first corner at the origin.
struct TargetGeometry {
  glm::dvec2 min{0.0}, max{0.0};  // the target's outer extent in the board plane (x, y)
};
TargetGeometry target_geometry(const ArTarget& target);

// One frame's measurement.
struct PoseMeasurement {
  bool found = false;
  glm::dvec3 rvec{0.0}, tvec{0.0};   // board -> camera (OpenCV), metres
  double rms_px = 0.0;               // reprojection RMS over the points used, pixels
  int points = 0;                    // corners used by solvePnP
  std::string detector;              // "findChessboardCorners", "findChessboardCornersSB", ...
  std::vector<glm::dvec2> image_points;  // the detected corners (distorted pixels)
};

// Detects the target in 8-bit BGR (or grey) images and solves its pose.
class Tracker {
 public:
  // Throws InputError for an unknown dictionary or unusable target.
  Tracker(const ArTarget& target, const Intrinsics& intrinsics);
  ~Tracker();
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;
  // `channels` 1 (grey) or 3 (BGR); rows top first, tightly packed.
  PoseMeasurement track(const std::uint8_t* pixels, int width, int height, int channels);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The chessboard's corner order is ambiguous: a cols x rows board looks the same turned half
// around. The rule fss applies: the order of findChessboardCorners is kept (it is the order
// calibrateCamera's sample extrinsics in left_intrinsics.yml use: verified on all 13 photos);
// corners from the SB fallback are put in the order whose first corner has the smaller u + v
// (nearer the image's top-left), which this function does.
void canonical_corner_order(std::vector<glm::dvec2>& corners, int cols, int rows);

// One-Euro filter of a pose: translation per component, rotation as a quaternion (sign kept
// continuous, renormalised). `t` in seconds.
class PoseFilter {
 public:
  explicit PoseFilter(const PoseSmoothing& options);
  void reset();
  // Returns the filtered pose.
  void filter(double t, glm::dvec3& rvec, glm::dvec3& tvec);

 private:
  PoseSmoothing o_;
  bool has_ = false;
  double t_prev_ = 0.0;
  double x_[7] = {0}, dx_[7] = {0};  // tx ty tz qw qx qy qz
};

// The pose a video frame is drawn with, frame after frame (what `fss ar` on a video and
// `fss live` share): the target tracked, its pose One-Euro smoothed; once it is lost, the last
// pose kept for up to ar.lost_frames frames, then none (the photo alone) until it is found
// again, when the filter restarts.
struct FramePose {
  enum class State { Tracked, Held, Lost };
  PoseMeasurement measured;           // this frame's detection
  State state = State::Lost;
  glm::dvec3 rvec{0.0}, tvec{0.0};    // the pose to draw with (smoothed or kept); not Lost
  const char* state_name() const;     // "tracked", "held", "lost"
};
class VideoPoseTracker {
 public:
  // Throws InputError for an unusable target (Tracker).
  VideoPoseTracker(const ArOptions& ar, const Intrinsics& intrinsics);
  ~VideoPoseTracker();
  // One frame (BGR8 or grey, rows top first, tightly packed) at `t` seconds; `frame` is its
  // index, for messages.
  FramePose next(const std::uint8_t* pixels, int width, int height, int channels, double t,
                 long frame);
  // Smoothing off: a tracked frame is drawn with its raw measurement (a live window's toggle;
  // the jitter measurement compares both).
  void set_smoothing(bool on);
  bool smoothing() const { return smoothing_; }

 private:
  int lost_frames_;
  std::unique_ptr<Tracker> tracker_;
  PoseFilter filter_;
  bool smoothing_ = true, have_pose_ = false;
  int lost_run_ = 0;
  glm::dvec3 rvec_{0.0}, tvec_{0.0};
};

// The scene's AR camera: intrinsics and the pose composed with the fixed board -> scene frame.
Camera ar_camera(const Camera& base, const Intrinsics& k, const glm::dvec3& rvec,
                 const glm::dvec3& tvec);
// Samples per pixel of an AR render whose scene file does not set render.msaa.
inline constexpr int kArMsaa = 4;
// The scene prepared for AR at the image size: render size = image size, receiver = the
// target's plane with `ar.margin` around the target, render.msaa = kArMsaa unless the file
// set it.
Scene ar_scene(const Scene& scene, const Intrinsics& k, int width, int height);

// The longest video fss ar reads or writes (about 55 minutes at 30 fps): `fss ar --video`
// keeps every frame's pose in memory for --pose-out; `fss ar synth-video --frames` is bounded
// by it too (docs/reliability.md).
inline constexpr long kMaxVideoFrames = 100000;

// What `fss ar` runs.
struct ArJob {
  Scene scene;                         // with scene.ar filled (flags already applied)
  std::filesystem::path output;        // PNG for a photo, MP4 for a video
  std::filesystem::path pose_out;      // JSON of per-frame poses; empty = none
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT) to stop a video cleanly
  // Called after each video frame: frames done, frames in all (0 = unknown), seconds spent.
  std::function<void(int, int, double)> progress;
  // Video: re-render the shadow maps every frame instead of keeping them while only the camera
  // moves (the light and objects of an AR scene stand still); for timing comparisons.
  bool redraw_shadows = false;
};
struct ArResult {
  int frames = 0;            // frames written
  int tracked = 0;           // frames where the target was found
  int held = 0;              // frames drawn with a kept pose while the target was lost
  bool interrupted = false;  // stopped by *stop; the output is still complete and playable
  std::string codec;         // video: the FourCC used
  std::vector<PoseMeasurement> poses;  // one per frame
  // Video: wall seconds of the whole loop (read, track, render, encode), frames drawn with
  // objects, the time Renderer::render took for them, and shadow passes rendered.
  double seconds = 0.0;
  int drawn = 0;
  double render_ms = 0.0;
  std::uint64_t shadow_passes = 0;
};
// Throws InputError (target not found in a photo, unreadable input, bad calibration) before
// anything is written.
ArResult run_ar(const ArJob& job);

}  // namespace fss
