// Core image input and 8-bit PNG output, so that the renderer needs no image library beyond
// these: JPEG through libjpeg-turbo (the field's decoder, fuzzed upstream), PNG in and out
// through the stb single-file libraries (Debian's libstb-dev). stb_image is built for PNG
// alone: its JPEG decoder indexes past a Huffman table on crafted files (found by
// fuzz/fuzz_image.cpp, docs/reliability.md), and the other formats it reads are not needed.
#include "fss/image.h"

#include <csetjmp>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include <fmt/format.h>
#include <jpeglib.h>

#define STB_IMAGE_IMPLEMENTATION
#define STBI_FAILURE_USERMSG
#define STBI_ONLY_PNG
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

std::string read_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open file", file.string()));
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

bool is_jpeg(const void* bytes, std::size_t size) {
  const auto* b = static_cast<const unsigned char*>(bytes);
  return size >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
}

// libjpeg reports errors through a callback that must not return: it jumps back to decode_jpeg.
struct JpegErrors {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};
extern "C" void jpeg_fail(j_common_ptr c) {
  auto* e = reinterpret_cast<JpegErrors*>(c->err);
  (*c->err->format_message)(c, e->message);
  std::longjmp(e->jump, 1);
}
extern "C" void jpeg_quiet(j_common_ptr) {}  // warnings (corrupt data it can decode past)

// Decodes JPEG bytes to RGB8, checking the size against the limits before any pixel memory is
// taken; with pixels == nullptr only the header is read. Returns an empty string on success,
// else libjpeg's or the limit's message. Only plain data lives across the setjmp.
std::string decode_jpeg(const std::string& name, const void* bytes, std::size_t size, int& w, int& h,
                        std::vector<std::uint8_t>* pixels) {
  jpeg_decompress_struct cinfo;
  JpegErrors errors;
  cinfo.err = jpeg_std_error(&errors.mgr);
  errors.mgr.error_exit = jpeg_fail;
  errors.mgr.output_message = jpeg_quiet;
  errors.message[0] = '\0';
  bool too_big = false;
  if (setjmp(errors.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return errors.message[0] ? std::string(errors.message) : std::string("not a JPEG image");
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, static_cast<const unsigned char*>(bytes), static_cast<unsigned long>(size));
  jpeg_read_header(&cinfo, TRUE);
  w = static_cast<int>(cinfo.image_width);
  h = static_cast<int>(cinfo.image_height);
  too_big = w < 1 || h < 1 || w > kMaxImageSide || h > kMaxImageSide ||
            static_cast<long long>(w) * h > kMaxImagePixels;
  if (too_big || !pixels) {
    jpeg_destroy_decompress(&cinfo);
    if (too_big) check_image_dimensions(name, w, h);  // throws, after libjpeg is done
    return {};
  }
  cinfo.out_color_space = JCS_RGB;  // grey and YCbCr files alike; CMYK is refused by libjpeg
  jpeg_start_decompress(&cinfo);
  pixels->assign(static_cast<std::size_t>(w) * h * 3, 0);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = pixels->data() + static_cast<std::size_t>(cinfo.output_scanline) * w * 3;
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return {};
}

// RGB8 from PNG or JPEG bytes; the reason in `why` when it fails.
bool decode_rgb(const std::string& name, const void* bytes, std::size_t size, Image& img, std::string& why) {
  img = Image{};
  img.channels = 3;
  if (is_jpeg(bytes, size)) {
    why = decode_jpeg(name, bytes, size, img.width, img.height, &img.pixels);
    return why.empty();
  }
  if (size > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    why = "too large";
    return false;
  }
  const auto* b = static_cast<const stbi_uc*>(bytes);
  int w = 0, h = 0, c = 0;
  if (stbi_info_from_memory(b, static_cast<int>(size), &w, &h, &c)) check_image_dimensions(name, w, h);
  std::uint8_t* data = stbi_load_from_memory(b, static_cast<int>(size), &w, &h, &c, 3);
  if (!data) {
    why = stbi_failure_reason() ? stbi_failure_reason() : "unknown format";
    return false;
  }
  img.width = w;
  img.height = h;
  img.pixels.assign(data, data + static_cast<std::size_t>(w) * h * 3);
  stbi_image_free(data);
  return true;
}
}  // namespace

void check_image_dimensions(const std::string& name, long long width, long long height) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide ||
      width * height > kMaxImagePixels)
    throw InputError(fmt::format("{}: image of {} x {} pixels exceeds the limit of {} pixels a side "
                                 "and {} in all", name, width, height, kMaxImageSide, kMaxImagePixels));
}

void check_image_file_dimensions(const std::filesystem::path& file) {
  const std::string bytes = read_bytes(file);
  int w = 0, h = 0, c = 0;
  if (is_jpeg(bytes.data(), bytes.size())) {
    decode_jpeg(file.string(), bytes.data(), bytes.size(), w, h, nullptr);  // throws past the limit
    return;
  }
  if (bytes.size() <= static_cast<std::size_t>(std::numeric_limits<int>::max()) &&
      stbi_info_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), static_cast<int>(bytes.size()), &w, &h, &c))
    check_image_dimensions(file.string(), w, h);
}

Image read_rgb_image(const std::filesystem::path& file) {
  check_file(file, "image");
  const std::string bytes = read_bytes(file);
  Image img;
  std::string why;
  if (!decode_rgb(file.string(), bytes.data(), bytes.size(), img, why))
    throw InputError(fmt::format("{}: cannot read image ({}; expected a JPEG or PNG photograph)",
                                 file.string(), why));
  return img;
}

Image decode_rgb_image(const void* bytes, std::size_t size, const std::string& name) {
  Image img;
  std::string why = size == 0 ? "no bytes" : "";
  if (size == 0 || !decode_rgb(name, bytes, size, img, why))
    throw InputError(fmt::format("{}: cannot decode image ({}; expected PNG or JPEG data)", name, why));
  return img;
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
