#include "ar/photo.h"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "fss/error.h"
#include "fss/image.h"

namespace fss {

cv::Mat read_photo_bgr(const std::filesystem::path& file) {
  const std::string name = file.string();
  check_image_file_dimensions(file);  // before OpenCV allocates what the header claims
  cv::Mat bgr;
  try {
    bgr = cv::imread(name, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    // OpenCV asserts on headers it finds implausible (a BMP 2^31 rows high): the file's fault.
    throw InputError(fmt::format("{}: cannot read image: {}", name, e.err));
  }
  if (bgr.empty())
    throw InputError(fmt::format("{}: cannot read image (missing, or not a JPEG/PNG/... photo)", name));
  return bgr;
}

}  // namespace fss
