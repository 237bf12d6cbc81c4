#pragma once
// Where a photo and the render meet (`fss ar`, `fss live`; docs/ar.md). By default the photo is
// kept: the layer is rendered with the pinhole model over a slightly larger field and
// distorted onto the photo as it is (ar/distorted_overlay.h), so that wherever nothing virtual
// is drawn and no shadow falls the output is the photo's bytes. With `undistort = true` the
// photo is undistorted (cv::initUndistortRectifyMap with newCameraMatrix = K) and the render
// goes over it with K; a lens without distortion takes that path either way: it is exact.
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "ar/distorted_overlay.h"
#include "fss/ar/ar.h"
#include "fss/renderer.h"

namespace fss {

// The calibration of [ar] intrinsics fitted to a w x h image, or the default without one.
Intrinsics ar_intrinsics(const ArOptions& ar, int w, int h);
bool has_distortion(const Intrinsics& k);

class PhotoCompositor {
 public:
  PhotoCompositor(const Intrinsics& k, int w, int h, bool undistort, const std::string& name);
  // The camera and image size the scene is rendered with.
  const Intrinsics& camera() const { return overlay_ ? overlay_->render_intrinsics() : k_; }
  int width() const { return overlay_ ? overlay_->render_width() : w_; }
  int height() const { return overlay_ ? overlay_->render_height() : h_; }
  // Once, for a renderer made for camera(), width() and height(): the layer's black photo.
  void attach(Renderer& renderer) const;
  // Before each render of the photo `bgr`: the undistorted photo as its background.
  void set_photo(Renderer& renderer, const cv::Mat& bgr) const;
  // The output picture, BGR8 at the photo's size: the render over `bgr`.
  cv::Mat compose(const Frame& frame, const cv::Mat& bgr) const;
  // The output picture when nothing is rendered (no pose).
  cv::Mat photo_alone(const cv::Mat& bgr) const;

 private:
  Intrinsics k_;
  int w_, h_;
  cv::Mat map1_, map2_;  // undistortion (undistort = true and a distorting lens)
  std::optional<DistortedOverlay> overlay_;
  cv::Mat undistorted_rgb(const cv::Mat& bgr) const;
};

}  // namespace fss
