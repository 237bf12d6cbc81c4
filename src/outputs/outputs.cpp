#include "fss/outputs/outputs.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fss/color.h"
#include "fss/error.h"
#include "fss/image.h"
#include "fss/io.h"

namespace fss {

namespace {

// OpenCV gates its OpenEXR codec behind OPENCV_IO_ENABLE_OPENEXR (opencv/opencv#21326, over
// the decoder's record with untrusted files); whether it is on when the variable is unset is
// a build choice (Debian's 4.6 says yes, upstream's default says no). OpenCV reads the
// variable once, at the codec's first use, so setting it here, before every EXR encode, is in
// time. An explicit setting by the user (e.g. 0) is kept: the encode then fails and says so.
void enable_openexr() {
  static const bool set = [] { return ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0) == 0; }();
  (void)set;
}

// Whether this OpenCV encodes EXR, found once by encoding one pixel; empty when it does, else
// why not. Checked with the file name, so a switched-off codec costs no render.
const std::string& exr_unavailable() {
  static const std::string why = [] {
    enable_openexr();
    std::vector<std::uint8_t> buf;
    std::string reason;
    try {
      if (cv::imencode(".exr", cv::Mat(1, 1, CV_32FC1, cv::Scalar(0.0)), buf)) return reason;
      reason = "OpenCV's EXR encoder failed";
    } catch (const cv::Exception& e) {
      reason = fmt::format("OpenCV cannot encode EXR ({})", e.what());
    }
    if (const char* v = std::getenv("OPENCV_IO_ENABLE_OPENEXR"); v && std::string(v) != "1")
      reason = fmt::format("OpenCV's OpenEXR codec is off (OPENCV_IO_ENABLE_OPENEXR={} in the "
                           "environment; unset it or set it to 1)", v);
    return reason;
  }();
  return why;
}

void encode_and_write(const std::filesystem::path& path, const cv::Mat& m, ImageFormat format) {
  std::vector<std::uint8_t> buf;
  const char* name = format == ImageFormat::Exr ? "EXR" : "PNG";
  bool ok = false;
  try {
    if (format == ImageFormat::Exr) {
      enable_openexr();
      // FLOAT, not the default HALF: the values bit for bit. The default compression is
      // ZIP, lossless.
      ok = cv::imencode(".exr", m, buf, {cv::IMWRITE_EXR_TYPE, cv::IMWRITE_EXR_TYPE_FLOAT});
    } else {
      ok = cv::imencode(".png", m, buf);
    }
  } catch (const cv::Exception& e) {
    throw RuntimeError(fmt::format("{}: {} encoding failed: {}", path.string(), name, e.what()));
  }
  if (!ok) throw RuntimeError(fmt::format("{}: {} encoding failed", path.string(), name));
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

std::uint16_t to16(float v) {
  if (!(v > 0.0f)) return 0;  // NaN and negatives to 0
  if (v >= 1.0f) return 65535;
  return static_cast<std::uint16_t>(std::lround(v * 65535.0f));
}

// The sRGB decoding function of IEC 61966-2-1 for each 8-bit value.
const std::array<float, 256>& srgb8_to_linear() {
  static const std::array<float, 256> lut = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      t[i] = static_cast<float>(srgb_to_linear(c));
    }
    return t;
  }();
  return lut;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
}  // namespace

ImageFormat check_output_name(const std::string& option, const std::filesystem::path& path,
                              OutputKind kind) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".png") return ImageFormat::Png;
  if (ext == ".exr") {
    if (const std::string& why = exr_unavailable(); !why.empty())
      throw RuntimeError(fmt::format("{} {}: cannot write EXR: {}", option, path.string(), why));
    return ImageFormat::Exr;
  }
  throw InputError(fmt::format(
      "{} {}: {}; expected a file name ending in .png or .exr", option, path.string(),
      kind == OutputKind::Composite
          ? "the composite is written as PNG (8-bit sRGB) or EXR (linear float RGB)"
          : "an AOV is written as PNG (16- or 8-bit grey) or EXR (32-bit float)"));
}

void write_png16(const std::filesystem::path& path, int w, int h, const std::uint16_t* grey) {
  cv::Mat m(h, w, CV_16UC1, const_cast<std::uint16_t*>(grey));
  encode_and_write(path, m, ImageFormat::Png);
}

void write_exr_grey(const std::filesystem::path& path, int w, int h, const float* grey) {
  cv::Mat m(h, w, CV_32FC1, const_cast<float*>(grey));
  encode_and_write(path, m, ImageFormat::Exr);
}

const std::vector<std::string>& aov_names() {
  static const std::vector<std::string> names = {"shadow", "visibility", "distance", "region", "mask"};
  return names;
}

void write_aov(const Frame& f, const std::string& name, const std::filesystem::path& path) {
  const auto& names = aov_names();
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw InputError(fmt::format("unknown AOV '{}': expected one of {}", name, fmt::join(names, ", ")));
  const bool exr = check_output_name("AOV " + name, path, OutputKind::Aov) == ImageFormat::Exr;
  const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
  if (name == "shadow" || name == "visibility" || name == "distance") {
    const std::vector<float>& src = name == "shadow" ? f.shadow : name == "visibility" ? f.visibility : f.distance;
    if (exr) return write_exr_grey(path, f.width, f.height, src.data());
    std::vector<std::uint16_t> px(n);
    for (std::size_t i = 0; i < n; ++i) px[i] = f.mask[i] ? to16(src[i]) : 0;
    return write_png16(path, f.width, f.height, px.data());
  }
  // region: 0 lit, 1 penumbra, 2 umbra; mask: 1 where the receiver or an object is seen.
  std::vector<int> level(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (f.mask[i]) level[i] = name == "region" ? f.region(i) : 1;
  if (exr) {
    std::vector<float> values(level.begin(), level.end());
    return write_exr_grey(path, f.width, f.height, values.data());
  }
  // 8-bit PNG: region 0, 128, 255; mask 255.
  const int scale = name == "region" ? 128 : 255;
  std::vector<std::uint8_t> px(n);
  for (std::size_t i = 0; i < n; ++i) px[i] = static_cast<std::uint8_t>(std::min(255, level[i] * scale));
  write_png(path, f.width, f.height, 1, px.data());
}

void write_composite(const Frame& f, const std::filesystem::path& path) {
  if (check_output_name("composite", path, OutputKind::Composite) == ImageFormat::Png)
    return write_png(path, f.width, f.height, 3, f.composite.data());
  // OpenCV's channel order is BGR.
  const auto& lut = srgb8_to_linear();
  cv::Mat m(f.height, f.width, CV_32FC3);
  for (int y = 0; y < f.height; ++y) {
    auto* row = m.ptr<cv::Vec3f>(y);
    const std::uint8_t* src = f.composite.data() + static_cast<std::size_t>(y) * f.width * 3;
    for (int x = 0; x < f.width; ++x)
      row[x] = {lut[src[3 * x + 2]], lut[src[3 * x + 1]], lut[src[3 * x]]};
  }
  encode_and_write(path, m, ImageFormat::Exr);
}

}  // namespace fss
