#pragma once
// Images in and out of the core: photographs, depth/disparity images and the 8-bit PNG of a
// composite (stb_image, stb_image_write, stb_image_resize). 16-bit and EXR outputs, and the
// choice of format from a file name, are the outputs layer's (fss/outputs/outputs.h).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fss {

// 8-bit samples, `channels` per pixel interleaved (RGB order), top row first.
struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<std::uint8_t> pixels;
};

// The largest image fss decodes: 16384 pixels a side and 2^27 pixels in all (a 16K x 8K
// panorama), checked from the header before any decoding, so that a header claiming
// 120000 x 90000 pixels is an error, not a 32 GB allocation (docs/scene-format.md).
inline constexpr int kMaxImageSide = 16384;
inline constexpr long long kMaxImagePixels = 1LL << 27;
// Throws InputError "NAME: image of W x H pixels exceeds ..." past those limits.
void check_image_dimensions(const std::string& name, long long width, long long height);
// The same check on a file's header when the core can read it (PNG, JPEG); files
// it cannot read are left to their reader.
void check_image_file_dimensions(const std::filesystem::path& file);

// A JPEG or PNG photograph as RGB8 (sRGB as stored). Throws InputError naming the file when it
// cannot be read.
Image read_rgb_image(const std::filesystem::path& file);
// An image file's bytes (PNG or JPEG: docs/reliability.md says why no other) as RGB8, as stored.
// Throws InputError starting with `name` when the bytes are not an image it can decode.
Image decode_rgb_image(const void* bytes, std::size_t size, const std::string& name);

// A single-channel 8- or 16-bit image (a depth or disparity map) as the stored integers.
struct GreyImage {
  int width = 0, height = 0;
  int bits = 8;                  // 8 or 16
  std::vector<float> values;     // the stored integers, top row first
};
// Throws InputError naming the file when it is missing, unreadable, or not one channel.
GreyImage read_grey_image(const std::filesystem::path& file);
// Width and height from the file's header alone; throws InputError as read_grey_image does.
void image_size(const std::filesystem::path& file, int& width, int& height);

// Resamples RGB8 sRGB pixels to width x height (filtered in linear light).
Image resize_rgb(const Image& image, int width, int height);

// An 8-bit PNG, `channels` 1 or 3 (RGB), top row first; written atomically (fss/io.h).
void write_png(const std::filesystem::path& path, int width, int height, int channels,
               const std::uint8_t* data);

}  // namespace fss
