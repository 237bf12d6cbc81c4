#pragma once
// The render's outputs as files: the composite and the AOVs. A file name's extension decides
// its format (.png or .exr, any case); any other name is refused as bad input before any work.
// Every write is atomic (fss/io.h). The outputs layer (component `outputs`) sits on the core
// and adds OpenCV's image codecs (PNG 16-bit, OpenEXR).
//
//              .png                               .exr (32-bit float, lossless)
//   composite  8-bit RGB, sRGB as rendered        linear-light RGB: the sRGB decode of each
//                                                 8-bit value (IEC 61966-2-1)
//   shadow,    16-bit grey, value * 65535         the Frame's floats, unclamped
//   visibility, (clamped to [0, 1])
//   distance
//   region     8-bit: 0 lit, 128 penumbra,        0 lit, 1 penumbra, 2 umbra
//              255 umbra
//   mask       8-bit: 255 receiver or object      1 receiver or object, 0 elsewhere
//
// The EXR composite is linear because OpenEXR's pixels are scene-linear by convention: the
// tools that read it (compositors, oiiotool, Blender) apply the display transform themselves,
// so sRGB-encoded values would be shown encoded twice, too bright and flat.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fss/image.h"
#include "fss/renderer.h"

namespace fss {

enum class OutputKind { Composite, Aov };
enum class ImageFormat { Png, Exr };

// The format `path`'s extension asks for. Throws InputError naming `option` (the flag or key
// it came from, e.g. "-o"), the file and the accepted extensions for any other name, and
// RuntimeError for .exr when this OpenCV cannot encode EXR (its OpenEXR codec switched off
// by OPENCV_IO_ENABLE_OPENEXR=0, or built without it). Call it for every output before any
// rendering work; the writers below call it again.
ImageFormat check_output_name(const std::string& option, const std::filesystem::path& path,
                              OutputKind kind);

// A 16-bit grey PNG, top row first (8-bit PNGs: fss::write_png in fss/image.h).
void write_png16(const std::filesystem::path& path, int width, int height,
                 const std::uint16_t* grey);
// A single-channel 32-bit float OpenEXR, top row first, the values bit for bit.
void write_exr_grey(const std::filesystem::path& path, int width, int height, const float* grey);

// The AOV names --aov accepts: shadow, visibility, distance, region, mask (formats above).
const std::vector<std::string>& aov_names();
// Throws InputError for an unknown name or a file name that is neither .png nor .exr.
void write_aov(const Frame& frame, const std::string& name, const std::filesystem::path& path);
// Throws InputError for a file name that is neither .png nor .exr.
void write_composite(const Frame& frame, const std::filesystem::path& path);

}  // namespace fss
