// Core image input and 8-bit PNG output, so that the renderer needs no image library beyond
// these: JPEG through libjpeg-turbo and PNG through libpng (the field's decoders, both fuzzed
// upstream), PNG out and resizing through the stb single-file libraries (Debian's libstb-dev).
// stb_image is not used for input: the fuzzer found its JPEG decoder indexing past a Huffman
// table and its PNG decoder passing a null pointer to memcpy (docs/reliability.md).
#include "fss/image.h"

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <jpeglib.h>
#include <png.h>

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

// The limits of fss/image.h, as a test; check_image_dimensions throws with the message.
bool within_image_limits(long long width, long long height) {
  return width >= 1 && height >= 1 && width <= kMaxImageSide && height <= kMaxImageSide &&
         width * height <= kMaxImagePixels;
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
  too_big = !within_image_limits(w, h);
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

bool is_png(const void* bytes, std::size_t size) {
  return size >= 8 && png_sig_cmp(static_cast<png_const_bytep>(bytes), 0, 8) == 0;
}

struct PngSource {
  const unsigned char* data;
  std::size_t size, at;
};
extern "C" void png_read_memory(png_structp png, png_bytep out, png_size_t n) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (src->size - src->at < n) png_error(png, "the file ends early");
  std::memcpy(out, src->data + src->at, n);
  src->at += n;
}
struct PngErrors {
  char message[256];
};
extern "C" void png_fail(png_structp png, png_const_charp message) {
  auto* e = static_cast<PngErrors*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", message);
  png_longjmp(png, 1);
}
extern "C" void png_quiet(png_structp, png_const_charp) {}

enum class PngWant { header, rgb8, grey };
struct PngImage {
  int width = 0, height = 0, channels = 0, bits = 0;
  std::vector<std::uint8_t> bytes;  // rgb8: RGB8 rows; grey: 8-bit or native-endian 16-bit samples
};

// Decodes PNG bytes as stb_image did: RGB8 takes the high byte of 16-bit samples, expands
// palettes and grey, drops alpha; grey keeps one channel's stored integers, 8 or 16 bits, and
// refuses anything else. The size is checked against the limits before pixel memory is taken.
// Returns an empty string on success, else libpng's or fss's message. Only plain data and
// objects made before the setjmp live across it.
std::string decode_png(const std::string& name, const void* bytes, std::size_t size, PngWant want, PngImage& out) {
  PngSource src{static_cast<const unsigned char*>(bytes), size, 0};
  PngErrors errors{};
  std::vector<png_bytep> rows;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &errors, png_fail, png_quiet);
  if (!png) return "out of memory";
  png_infop info = png_create_info_struct(png);
  bool too_big = false;
  std::string refused;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return "out of memory";
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return errors.message[0] ? std::string(errors.message) : std::string("not a PNG image");
  }
  png_set_read_fn(png, &src, png_read_memory);
  // libpng's own limit (1000000 a side) stays; fss's, with its message, is checked below.
  png_set_chunk_malloc_max(png, 64u << 20);  // text and ICC chunks: no photo needs more
  png_read_info(png, info);
  png_uint_32 w = 0, h = 0;
  int depth = 0, colour = 0;
  png_get_IHDR(png, info, &w, &h, &depth, &colour, nullptr, nullptr, nullptr);
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.bits = depth;
  out.channels = png_get_channels(png, info);
  too_big = !within_image_limits(w, h);
  if (want == PngWant::grey && (colour != PNG_COLOR_TYPE_GRAY || png_get_valid(png, info, PNG_INFO_tRNS)))
    refused = fmt::format("{}: expected a single-channel 8- or 16-bit depth or disparity image, got {} "
                          "channel(s) of {}-bit samples", name, out.channels, depth);
  if (too_big || want == PngWant::header || !refused.empty()) {
    png_destroy_read_struct(&png, &info, nullptr);
    if (too_big) check_image_dimensions(name, out.width, out.height);  // throws, after libpng is done
    if (!refused.empty()) throw InputError(refused);
    return {};
  }
  if (want == PngWant::rgb8) {
    if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (colour == PNG_COLOR_TYPE_GRAY || colour == PNG_COLOR_TYPE_GRAY_ALPHA) {
      if (depth < 8) png_set_expand_gray_1_2_4_to_8(png);
      png_set_gray_to_rgb(png);
    }
    if (depth == 16) png_set_strip_16(png);
    png_set_strip_alpha(png);
  } else {
    if (depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (depth == 16) png_set_swap(png);  // PNG stores big-endian samples
  }
  png_read_update_info(png, info);
  const std::size_t stride = png_get_rowbytes(png, info);
  const std::size_t expected = static_cast<std::size_t>(w) * (want == PngWant::rgb8 ? 3 : depth == 16 ? 2 : 1);
  if (stride != expected) png_error(png, "unexpected row layout after conversion");
  out.bytes.assign(stride * h, 0);
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = out.bytes.data() + stride * y;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  out.bits = want == PngWant::rgb8 ? 8 : (depth == 16 ? 16 : 8);
  out.channels = want == PngWant::rgb8 ? 3 : 1;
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
  if (!is_png(bytes, size)) {
    why = "not a PNG or JPEG image";
    return false;
  }
  PngImage png;
  why = decode_png(name, bytes, size, PngWant::rgb8, png);
  if (!why.empty()) return false;
  img.width = png.width;
  img.height = png.height;
  img.pixels = std::move(png.bytes);
  return true;
}
}  // namespace

void check_image_dimensions(const std::string& name, long long width, long long height) {
  if (!within_image_limits(width, height))
    throw InputError(fmt::format("{}: image of {} x {} pixels exceeds the limit of {} pixels a side "
                                 "and {} in all", name, width, height, kMaxImageSide, kMaxImagePixels));
}

void check_image_file_dimensions(const std::filesystem::path& file) {
  // Only a JPEG or PNG is read whole (a panorama in another format is left to its reader).
  char signature[8] = {};
  std::ifstream(file, std::ios::binary).read(signature, sizeof signature);
  if (!is_jpeg(signature, sizeof signature) && !is_png(signature, sizeof signature)) return;
  const std::string bytes = read_text_file(file);
  int w = 0, h = 0;
  if (is_jpeg(bytes.data(), bytes.size())) {
    decode_jpeg(file.string(), bytes.data(), bytes.size(), w, h, nullptr);  // throws past the limit
  } else if (is_png(bytes.data(), bytes.size())) {
    PngImage header;
    decode_png(file.string(), bytes.data(), bytes.size(), PngWant::header, header);  // throws past the limit
  }
}

Image read_rgb_image(const std::filesystem::path& file) {
  check_file(file, "image");
  const std::string bytes = read_text_file(file);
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
  const std::string bytes = read_text_file(file);
  if (!is_png(bytes.data(), bytes.size()))
    throw InputError(fmt::format("{}: cannot read depth image (expected an 8- or 16-bit PNG)", name));
  PngImage png;
  const std::string why = decode_png(name, bytes.data(), bytes.size(), PngWant::grey, png);
  if (!why.empty()) throw InputError(fmt::format("{}: cannot read depth image ({})", name, why));
  GreyImage img;
  img.width = png.width;
  img.height = png.height;
  img.bits = png.bits;
  const std::size_t n = static_cast<std::size_t>(png.width) * png.height;
  img.values.resize(n);
  if (png.bits == 16) {
    for (std::size_t i = 0; i < n; ++i) {
      std::uint16_t v;
      std::memcpy(&v, png.bytes.data() + 2 * i, 2);
      img.values[i] = v;
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) img.values[i] = png.bytes[i];
  }
  return img;
}

void image_size(const std::filesystem::path& file, int& width, int& height) {
  check_file(file, "depth image");
  const std::string bytes = read_text_file(file);
  PngImage header;
  std::string why = is_png(bytes.data(), bytes.size())
                        ? decode_png(file.string(), bytes.data(), bytes.size(), PngWant::header, header)
                        : std::string("not a PNG");
  if (!why.empty())
    throw InputError(fmt::format("{}: cannot read depth image (expected an 8- or 16-bit PNG)", file.string()));
  width = header.width;
  height = header.height;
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
