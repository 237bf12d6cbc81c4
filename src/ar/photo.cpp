#include "ar/photo.h"

#include <opencv2/imgproc.hpp>

#include "fss/image.h"

namespace fss {

cv::Mat read_photo_bgr(const std::filesystem::path& file) {
  Image rgb = read_rgb_image(file);  // InputError naming the file, size limits from the header
  cv::Mat view(rgb.height, rgb.width, CV_8UC3, rgb.pixels.data());
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace fss
