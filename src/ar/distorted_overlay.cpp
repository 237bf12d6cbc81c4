#include "ar/distorted_overlay.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "fss/color.h"
#include "fss/error.h"

namespace fss {
namespace {

// The undistorted pixel positions (camera matrix K) of distorted pixel positions `pts`.
// Iterated to 1e-9 rather than OpenCV's default 5 steps, which leave tenths of a pixel near
// the corners of a strongly distorted lens.
std::vector<cv::Point2f> undistort(const std::vector<cv::Point2f>& pts, const cv::Mat& K,
                                   const cv::Mat& D) {
  std::vector<cv::Point2f> out;
  cv::undistortPoints(pts, out, K, D, cv::noArray(), K,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-9));
  return out;
}

// Larger fields than this (a fisheye-like calibration) are clamped: the render stays within
// twice the photo's side.
constexpr double kMaxGrowth = 2.0;

}  // namespace

DistortedOverlay::DistortedOverlay(const Intrinsics& k, int width, int height)
    : width_(width), height_(height) {
  const cv::Mat K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const cv::Mat D(k.distortion, true);
  // Every photo pixel's undistorted position: the warp's table and, from its extent, the field.
  std::vector<cv::Point2f> pixels;
  pixels.reserve(static_cast<std::size_t>(width) * height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) pixels.emplace_back(static_cast<float>(x), static_cast<float>(y));
  const std::vector<cv::Point2f> u = undistort(pixels, K, D);
  float x0 = 0.0f, y0 = 0.0f, x1 = static_cast<float>(width - 1), y1 = static_cast<float>(height - 1);
  for (const cv::Point2f& p : u) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  const float gx = static_cast<float>((kMaxGrowth - 1.0) * 0.5 * width);
  const float gy = static_cast<float>((kMaxGrowth - 1.0) * 0.5 * height);
  x0 = std::max(x0, -gx);
  y0 = std::max(y0, -gy);
  x1 = std::min(x1, static_cast<float>(width - 1) + gx);
  y1 = std::min(y1, static_cast<float>(height - 1) + gy);
  // A pixel of margin on each side for the bilinear lookup.
  const int ox = static_cast<int>(std::floor(x0)) - 1, oy = static_cast<int>(std::floor(y0)) - 1;
  render_w_ = static_cast<int>(std::ceil(x1)) + 2 - ox;
  render_h_ = static_cast<int>(std::ceil(y1)) + 2 - oy;
  render_k_ = k;
  render_k_.cx = k.cx - ox;
  render_k_.cy = k.cy - oy;
  render_k_.distortion.clear();
  render_k_.width = render_w_;
  render_k_.height = render_h_;
  map_x_.create(height, width, CV_32F);
  map_y_.create(height, width, CV_32F);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const cv::Point2f& p = u[static_cast<std::size_t>(y) * width + x];
      const bool ok = std::isfinite(p.x) && std::isfinite(p.y);
      map_x_.at<float>(y, x) = ok ? p.x - static_cast<float>(ox) : -1e6f;
      map_y_.at<float>(y, x) = ok ? p.y - static_cast<float>(oy) : -1e6f;
    }
  black_.assign(static_cast<std::size_t>(render_w_) * render_h_ * 3, 0);
}

cv::Mat DistortedOverlay::composite(const Frame& layer, const cv::Mat& bgr) const {
  if (layer.width != render_w_ || layer.height != render_h_ ||
      layer.transmittance.size() != static_cast<std::size_t>(render_w_) * render_h_)
    throw RuntimeError("distorted overlay: the layer is not the size it was rendered at");
  static const std::array<float, 256> lin = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[i] = srgb_to_linear(static_cast<float>(i) / 255.0f);
    return t;
  }();
  // The layer in linear light, premultiplied, with its transmittance: what the warp blends.
  cv::Mat rgba(render_h_, render_w_, CV_32FC4);
  for (int y = 0; y < render_h_; ++y)
    for (int x = 0; x < render_w_; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * render_w_ + x;
      rgba.at<cv::Vec4f>(y, x) = cv::Vec4f(lin[layer.composite[3 * i]], lin[layer.composite[3 * i + 1]],
                                           lin[layer.composite[3 * i + 2]],
                                           static_cast<float>(layer.transmittance[i]) / 255.0f);
    }
  cv::Mat warped;
  // Outside the field: nothing virtual, the photo shows whole.
  cv::remap(rgba, warped, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(0.0, 0.0, 0.0, 1.0));
  cv::Mat out = bgr.clone();
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const cv::Vec4f& l = warped.at<cv::Vec4f>(y, x);
      // Untouched: the photo's bytes (the blend of four identical texels is exact).
      if (l[0] == 0.0f && l[1] == 0.0f && l[2] == 0.0f && l[3] == 1.0f) continue;
      cv::Vec3b& p = out.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) {
        const float photo = lin[p[2 - c]];  // BGR: channel 2 - c is RGB's c
        p[2 - c] = linear_to_srgb8(l[c] + l[3] * photo);
      }
    }
  return out;
}

}  // namespace fss
