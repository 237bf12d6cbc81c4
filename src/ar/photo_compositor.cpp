// The photo and the render composited (ar/photo_compositor.h).
#include "ar/photo_compositor.h"

#include <algorithm>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

namespace fss {

Intrinsics ar_intrinsics(const ArOptions& ar, int w, int h) {
  if (ar.intrinsics.empty()) {
    spdlog::info("no calibration file: default intrinsics f = {} px, centre of the image",
                 std::max(w, h));
    return default_intrinsics(w, h);
  }
  return fit_intrinsics(load_intrinsics(ar.intrinsics), w, h);
}

bool has_distortion(const Intrinsics& k) {
  for (double d : k.distortion)
    if (d != 0.0) return true;
  return false;
}

PhotoCompositor::PhotoCompositor(const Intrinsics& k, int w, int h, bool undistort,
                                 const std::string& name)
    : k_(k), w_(w), h_(h) {
  if (!has_distortion(k)) return;
  if (undistort) {
    // Undistortion as a remap table, built once per image size.
    cv::Mat K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    cv::initUndistortRectifyMap(K, cv::Mat(k.distortion, true), cv::Mat(), K, cv::Size(w, h),
                                CV_16SC2, map1_, map2_);
    return;
  }
  overlay_.emplace(k, w, h);
  spdlog::info("{}: the layer rendered over a {}x{} pinhole field, distorted onto the {}x{} photo",
               name, overlay_->render_width(), overlay_->render_height(), w, h);
}

cv::Mat PhotoCompositor::undistorted_rgb(const cv::Mat& bgr) const {
  cv::Mat u = bgr;
  if (!map1_.empty()) cv::remap(bgr, u, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::Mat rgb;
  cv::cvtColor(u, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

void PhotoCompositor::attach(Renderer& renderer) const {
  if (overlay_)
    renderer.set_background(overlay_->black().data(), overlay_->render_width(),
                            overlay_->render_height());
}

void PhotoCompositor::set_photo(Renderer& renderer, const cv::Mat& bgr) const {
  if (overlay_) return;
  const cv::Mat rgb = undistorted_rgb(bgr);
  renderer.set_background(rgb.ptr<std::uint8_t>(), rgb.cols, rgb.rows);
}

cv::Mat PhotoCompositor::compose(const Frame& frame, const cv::Mat& bgr) const {
  if (overlay_) return overlay_->composite(frame, bgr);
  cv::Mat out;
  cv::cvtColor(cv::Mat(h_, w_, CV_8UC3, const_cast<std::uint8_t*>(frame.composite.data())), out,
               cv::COLOR_RGB2BGR);
  return out;
}

cv::Mat PhotoCompositor::photo_alone(const cv::Mat& bgr) const {
  if (overlay_) return bgr;
  cv::Mat out;
  cv::cvtColor(undistorted_rgb(bgr), out, cv::COLOR_RGB2BGR);
  return out;
}

}  // namespace fss
