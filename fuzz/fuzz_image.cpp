// Photos and depth maps: read_rgb_image (backgrounds, textures), read_grey_image (depth
// receivers) and the header check that runs before OpenCV decodes an AR photo. The first byte
// picks the file name's extension; the readers go by the bytes.
#include <opencv2/imgcodecs.hpp>

#include "fss/image.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".png", ".jpg", ".bmp", ".hdr"};
  const auto file = fss::fuzz::scratch_file(data + 1, size - 1, kExtensions[data[0] % 4]);
  fss::fuzz::expect_only_input_errors([&] { (void)fss::read_rgb_image(file); });
  fss::fuzz::expect_only_input_errors([&] { (void)fss::read_grey_image(file); });
  fss::fuzz::expect_only_input_errors([&] {
    fss::check_image_file_dimensions(file);  // as fss ar does before cv::imread
    (void)cv::imread(file.string(), cv::IMREAD_COLOR);
  });
  return 0;
}
