// Fuzzy system files through fuzzylite's importers and fss's checks (FuzzySystem::load). The
// first byte picks the format (FLL, FIS or FCL), the rest is the file.
#include "fss/fuzzy.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".fll", ".fis", ".fcl"};
  const auto file = fss::fuzz::scratch_file(data + 1, size - 1, kExtensions[data[0] % 3]);
  fss::fuzz::expect_only_input_errors([&] {
    fss::FuzzySystem system = fss::FuzzySystem::load(file);
    // What the renderer does next with a system it accepted: evaluate it at the corners.
    for (double v : {0.0, 0.5, 1.0}) (void)system.evaluate(std::vector<double>(system.inputs().size(), v));
  });
  return 0;
}
