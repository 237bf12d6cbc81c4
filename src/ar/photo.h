#pragma once
// A photo as fss ar reads it (any format OpenCV decodes), with the size limits of fss/image.h
// checked from the header first where the core can read it (PNG, JPEG).
#include <filesystem>

#include <opencv2/core.hpp>

namespace fss {

// BGR8. Throws InputError naming the file when it is missing, too large, or not an image;
// OpenCV's own size assertion (formats the core cannot pre-check) becomes InputError too.
cv::Mat read_photo_bgr(const std::filesystem::path& file);

}  // namespace fss
