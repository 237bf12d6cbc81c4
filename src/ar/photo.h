#pragma once
// A photo as fss ar reads it: JPEG or PNG through the core's decoders (libjpeg-turbo,
// libpng), never through cv::imread, which tries every decoder OpenCV was built with (GDCM's
// DICOM reader spun on a fuzzed file) and asserts on implausible headers.
#include <filesystem>

#include <opencv2/core.hpp>

namespace fss {

// BGR8. Throws InputError naming the file when it is missing, too large, or not a JPEG or PNG.
cv::Mat read_photo_bgr(const std::filesystem::path& file);

}  // namespace fss
