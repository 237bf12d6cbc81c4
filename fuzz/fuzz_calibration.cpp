// Camera calibration files (cv::FileStorage YAML, XML or JSON) through load_intrinsics. The
// first byte picks the format.
#include "fss/ar/ar.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".yml", ".xml", ".json"};
  const auto file = fss::fuzz::scratch_file(data + 1, size - 1, kExtensions[data[0] % 3]);
  fss::fuzz::expect_only_input_errors([&] {
    fss::Intrinsics k = fss::load_intrinsics(file);
    (void)fss::fit_intrinsics(k, 640, 480);
  });
  return 0;
}
