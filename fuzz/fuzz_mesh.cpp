// Mesh files through load_model, the path fss render takes (Assimp with validation, then
// fss's own header, index and finiteness checks). The first byte picks the format.
#include "fss/mesh.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".off", ".ply", ".obj", ".gltf", ".glb", ".stl"};
  const auto file = fss::fuzz::scratch_file(data + 1, size - 1, kExtensions[data[0] % 6]);
  fss::fuzz::expect_only_input_errors([&] { (void)fss::load_model(file); });
  return 0;
}
