// The scene parser (TOML through toml++, then fss's own reader), from text as load_scene
// reads it. Relative paths resolve against a folder that does not exist, so no file is read.
#include "fss/scene.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  fss::fuzz::expect_only_input_errors([&] { fss::parse_scene(text, "fuzz.toml", "/nonexistent-fss-fuzz"); });
  return 0;
}
