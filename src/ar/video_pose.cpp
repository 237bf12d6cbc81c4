// The pose of each video frame: tracked and smoothed, kept while the target is briefly lost
// (fss/ar/ar.h, VideoPoseTracker). Shared by `fss ar` on a video and `fss live`.
#include <spdlog/spdlog.h>

#include "fss/ar/ar.h"

namespace fss {

const char* FramePose::state_name() const {
  switch (state) {
    case State::Tracked: return "tracked";
    case State::Held: return "held";
    case State::Lost: return "lost";
  }
  return "lost";
}

VideoPoseTracker::VideoPoseTracker(const ArOptions& ar, const Intrinsics& intrinsics)
    : lost_frames_(ar.lost_frames), tracker_(std::make_unique<Tracker>(ar.target, intrinsics)), filter_(ar.smoothing) {}

VideoPoseTracker::~VideoPoseTracker() = default;

void VideoPoseTracker::set_smoothing(bool on) {
  if (on != smoothing_) filter_.reset();
  smoothing_ = on;
}

FramePose VideoPoseTracker::next(const std::uint8_t* pixels, int width, int height, int channels,
                                 double t, long frame) {
  FramePose p;
  p.measured = tracker_->track(pixels, width, height, channels);
  if (p.measured.found) {
    if (lost_run_ > 0 && frame > 0) spdlog::info("frame {}: target found again", frame);
    rvec_ = p.measured.rvec;
    tvec_ = p.measured.tvec;
    if (smoothing_) filter_.filter(t, rvec_, tvec_);
    have_pose_ = true;
    lost_run_ = 0;
    p.state = FramePose::State::Tracked;
  } else {
    ++lost_run_;
    if (have_pose_ && lost_run_ <= lost_frames_) {
      if (lost_run_ == 1)
        spdlog::warn("frame {}: target lost, keeping the last pose for up to {} frames", frame,
                     lost_frames_);
      p.state = FramePose::State::Held;
    } else {
      if (have_pose_)
        spdlog::warn("frame {}: target lost for more than {} frames, showing the photo alone",
                     frame, lost_frames_);
      else if (frame == 0 || lost_run_ == 1)
        spdlog::warn("frame {}: target not found, showing the photo alone", frame);
      have_pose_ = false;
      filter_.reset();
      p.state = FramePose::State::Lost;
    }
  }
  if (p.state != FramePose::State::Lost) {
    p.rvec = rvec_;
    p.tvec = tvec_;
  }
  return p;
}

}  // namespace fss
