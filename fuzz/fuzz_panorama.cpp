// HDR panoramas (OpenEXR, Radiance HDR) through load_environment, as [environment] and
// fss light estimate read them. The first byte picks the format.
#include "fss/ar/environment.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".exr", ".hdr"};
  const auto file = fss::fuzz::scratch_file(data + 1, size - 1, kExtensions[data[0] % 2]);
  fss::fuzz::expect_only_input_errors([&] { (void)fss::load_environment(file); });
  return 0;
}
