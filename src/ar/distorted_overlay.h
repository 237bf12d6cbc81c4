#pragma once
// The virtual layer drawn where the lens puts it (docs/ar.md, "Lens distortion"). The scene is
// rendered with the pinhole model over a field a little larger than the photo's (every
// distorted pixel's undistorted position inside it), over a black photo: the composite is then
// the layer premultiplied and Frame::transmittance what of the photo shows through. The layer
// is warped into the distorted image (for each photo pixel, its undistorted position, from
// cv::undistortPoints) and composited over the untouched photo in linear light; a pixel that
// nothing virtual touches is the photo's bytes exactly.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "fss/ar/ar.h"
#include "fss/renderer.h"

namespace fss {

class DistortedOverlay {
 public:
  // For a photo of width x height with the calibration `k` (distortion coefficients kept).
  DistortedOverlay(const Intrinsics& k, int width, int height);
  // The pinhole camera to render with: k's focal lengths, the principal point moved into the
  // larger field, no distortion; and that field's size.
  const Intrinsics& render_intrinsics() const { return render_k_; }
  int render_width() const { return render_w_; }
  int render_height() const { return render_h_; }
  // A black RGB8 photo of the render's size (Renderer::set_background).
  const std::vector<std::uint8_t>& black() const { return black_; }
  // `layer` rendered over black() -> the distorted photo `bgr` (BGR8, width x height) with the
  // layer warped onto it, BGR8.
  cv::Mat composite(const Frame& layer, const cv::Mat& bgr) const;

 private:
  Intrinsics render_k_;
  int width_ = 0, height_ = 0, render_w_ = 0, render_h_ = 0;
  cv::Mat map_x_, map_y_;  // CV_32F, photo pixel -> render pixel (OpenCV centres)
  std::vector<std::uint8_t> black_;
};

}  // namespace fss
