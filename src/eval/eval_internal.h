#pragma once
// fss eval's own machinery (private to fss::tools; tests reach it through the source tree):
// the reference cache's binary frame files and the error heat maps.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fss/renderer.h"

namespace fss {

// Binary AOV dump (all of a Frame) and back; read returns false when the file is missing or
// its key differs.
void write_frame(const std::filesystem::path& path, const Frame& f, const std::string& key);
bool read_frame(const std::filesystem::path& path, const std::string& key, Frame& f);

// Colour heat map of |a - b| over mask (grey elsewhere) with a colour bar, RGB8, returned
// with its size (wider than w by the bar). Errors are clamped at `max_error`.
std::vector<std::uint8_t> error_heat_map(const std::vector<float>& a, const std::vector<float>& b,
                                         const std::vector<std::uint8_t>& mask, int w, int h,
                                         float max_error, int& out_w, int& out_h);

}  // namespace fss
