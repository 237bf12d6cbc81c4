#pragma once
// The render's outputs as files: the composite and the AOVs. Every write is atomic (fss/io.h).
// The outputs layer (component `outputs`) sits on the core and adds OpenCV's image codecs.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fss/image.h"
#include "fss/renderer.h"

namespace fss {

// A 16-bit grey PNG, top row first (8-bit PNGs: fss::write_png in fss/image.h).
void write_png16(const std::filesystem::path& path, int width, int height,
                 const std::uint16_t* grey);

// The AOV names --aov accepts: shadow, visibility, distance (16-bit grey, value * 65535),
// region (8-bit: 0 lit, 128 penumbra, 255 umbra), mask (8-bit: 255 receiver or object).
const std::vector<std::string>& aov_names();
// Throws InputError for an unknown name.
void write_aov(const Frame& frame, const std::string& name, const std::filesystem::path& path);
void write_composite(const Frame& frame, const std::filesystem::path& path);

}  // namespace fss
