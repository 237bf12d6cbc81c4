#pragma once
// Shared by the libFuzzer targets (docs/reliability.md): the readers under test take file
// names, as the command line hands them, so each input is written to a scratch file in a
// memory-backed folder first. InputError is the expected answer to bad bytes; anything else
// (another exception, a crash, a sanitizer report, a hang) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "fss/error.h"

namespace fss::fuzz {

// A per-process scratch file ending in `extension`, rewritten with every input.
inline std::filesystem::path scratch_file(const std::uint8_t* data, std::size_t size,
                                          const std::string& extension) {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    d /= "fss-fuzz-" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  const auto file = dir / ("input" + extension);
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                 static_cast<std::streamsize>(size));
  return file;
}

// Runs `f`; InputError is fine, any other exception aborts (a finding).
template <typename F>
void expect_only_input_errors(F&& f) {
  try {
    f();
  } catch (const fss::InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not an InputError: %s\n", e.what());
    std::abort();
  }
}

}  // namespace fss::fuzz
