// Core image input and 8-bit PNG output through the stb single-file libraries (Debian's
// libstb-dev), so that the renderer needs no image library beyond them.
#include "fss/image.h"

#include <limits>

#include <fmt/format.h>

#define STB_IMAGE_IMPLEMENTATION
#define STBI_FAILURE_USERMSG
#include <stb/stb_image.h>
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#define STB_IMAGE_RESIZE_IMPLEMENTATION
#include <stb/stb_image_resize.h>

#include "fss/error.h"
#include "fss/io.h"

namespace fss {

namespace {
void check_file(const std::filesystem::path& file, const char* what) {
  std::error_code ec;
  if (file.empty() || !std::filesystem::is_regular_file(file, ec))
    throw InputError(fmt::format("{}: {} not found", file.string(), what));
}
// stb's w x h RGB8 pixels into an Image; frees them.
Image take_rgb(std::uint8_t* data, int w, int h) {
  Image img;
  img.width = w;
  img.height = h;
  img.channels = 3;
  img.pixels.assign(data, data + static_cast<std::size_t>(w) * h * 3);
  stbi_image_free(data);
  return img;
}
}  // namespace

void check_image_dimensions(const std::string& name, long long width, long long height) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide ||
      width * height > kMaxImagePixels)
    throw InputError(fmt::format("{}: image of {} x {} pixels exceeds the limit of {} pixels a side "
                                 "and {} in all", name, width, height, kMaxImageSide, kMaxImagePixels));
}

void check_image_file_dimensions(const std::filesystem::path& file) {
  int w = 0, h = 0, c = 0;
  if (stbi_info(file.string().c_str(), &w, &h, &c)) check_image_dimensions(file.string(), w, h);
}

Image read_rgb_image(const std::filesystem::path& file) {
  check_file(file, "image");
  check_image_file_dimensions(file);
  int w = 0, h = 0, c = 0;
  std::uint8_t* data = stbi_load(file.string().c_str(), &w, &h, &c, 3);
  if (!data)
    throw InputError(fmt::format("{}: cannot read image ({}; expected a JPEG or PNG photograph)",
                                 file.string(), stbi_failure_reason()));
  return take_rgb(data, w, h);
}

Image decode_rgb_image(const void* bytes, std::size_t size, const std::string& name) {
  int w = 0, h = 0, c = 0;
  std::uint8_t* data = nullptr;
  const char* reason = size == 0 ? "no bytes" : nullptr;
  if (size > static_cast<std::size_t>(std::numeric_limits<int>::max())) reason = "too large";
  if (!reason) {
    int iw = 0, ih = 0, ic = 0;
    if (stbi_info_from_memory(static_cast<const stbi_uc*>(bytes), static_cast<int>(size), &iw, &ih, &ic))
      check_image_dimensions(name, iw, ih);
    data = stbi_load_from_memory(static_cast<const stbi_uc*>(bytes), static_cast<int>(size), &w,
                                 &h, &c, 3);
    if (!data) reason = stbi_failure_reason() ? stbi_failure_reason() : "unknown format";
  }
  if (!data)
    throw InputError(fmt::format("{}: cannot decode image ({}; expected PNG or JPEG data)", name, reason));
  return take_rgb(data, w, h);
}

GreyImage read_grey_image(const std::filesystem::path& file) {
  check_file(file, "depth image");
  const std::string name = file.string();
  int w = 0, h = 0, c = 0;
  if (!stbi_info(name.c_str(), &w, &h, &c))
    throw InputError(fmt::format("{}: cannot read depth image (expected an 8- or 16-bit PNG)", name));
  check_image_dimensions(name, w, h);
  const bool sixteen = stbi_is_16_bit(name.c_str()) != 0;
  if (c != 1)
    throw InputError(fmt::format(
        "{}: expected a single-channel 8- or 16-bit depth or disparity image, got {} channel(s) "
        "of {}-bit samples", name, c, sixteen ? 16 : 8));
  GreyImage img;
  img.bits = sixteen ? 16 : 8;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  if (sixteen) {
    std::uint16_t* d = stbi_load_16(name.c_str(), &w, &h, &c, 1);
    if (!d) throw InputError(fmt::format("{}: cannot read depth image ({})", name, stbi_failure_reason()));
    img.values.assign(d, d + n);
    stbi_image_free(d);
  } else {
    std::uint8_t* d = stbi_load(name.c_str(), &w, &h, &c, 1);
    if (!d) throw InputError(fmt::format("{}: cannot read depth image ({})", name, stbi_failure_reason()));
    img.values.assign(d, d + n);
    stbi_image_free(d);
  }
  img.width = w;
  img.height = h;
  return img;
}

void image_size(const std::filesystem::path& file, int& width, int& height) {
  check_file(file, "depth image");
  int c = 0;
  if (!stbi_info(file.string().c_str(), &width, &height, &c))
    throw InputError(fmt::format("{}: cannot read depth image (expected an 8- or 16-bit PNG)",
                                 file.string()));
}

Image resize_rgb(const Image& image, int width, int height) {
  Image out;
  out.width = width;
  out.height = height;
  out.channels = 3;
  out.pixels.resize(static_cast<std::size_t>(width) * height * 3);
  if (!stbir_resize_uint8_srgb(image.pixels.data(), image.width, image.height, 0,
                               out.pixels.data(), width, height, 0, 3, STBIR_ALPHA_CHANNEL_NONE, 0))
    throw RuntimeError(fmt::format("resizing a {}x{} image to {}x{} failed", image.width,
                                   image.height, width, height));
  return out;
}

void write_png(const std::filesystem::path& path, int w, int h, int channels, const std::uint8_t* data) {
  std::string bytes;
  auto sink = [](void* ctx, void* d, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(d), static_cast<std::size_t>(size));
  };
  if (!stbi_write_png_to_func(sink, &bytes, w, h, channels, data, w * channels))
    throw RuntimeError(fmt::format("{}: PNG encoding failed", path.string()));
  write_file_atomic(path, bytes);
}

}  // namespace fss
