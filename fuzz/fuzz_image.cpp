// Photos and depth maps: read_rgb_image (backgrounds, textures), read_grey_image (depth
// receivers) and read_photo_bgr (fss ar's photos, through OpenCV). The first byte
// picks the file name's extension; the readers go by the bytes.
#include "ar/photo.h"
#include "fss/image.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".png", ".jpg", ".bmp", ".hdr"};
  const auto file = fss::fuzz::scratch_file(data + 1, size - 1, kExtensions[data[0] % 4]);
  fss::fuzz::expect_only_input_errors([&] { (void)fss::read_rgb_image(file); });
  fss::fuzz::expect_only_input_errors([&] { (void)fss::read_grey_image(file); });
  fss::fuzz::expect_only_input_errors([&] { (void)fss::read_photo_bgr(file); });  // fss ar's photos
  return 0;
}
