#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fss/error.h"
#include "fss/image.h"
#include "fss/outputs/outputs.h"
#include "fss/io.h"

namespace fss {

namespace {
void encode_and_write(const std::filesystem::path& path, const cv::Mat& m) {
  std::vector<std::uint8_t> buf;
  if (!cv::imencode(".png", m, buf))
    throw RuntimeError(fmt::format("{}: PNG encoding failed", path.string()));
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

std::uint16_t to16(float v) {
  if (!(v > 0.0f)) return 0;  // NaN and negatives to 0
  if (v >= 1.0f) return 65535;
  return static_cast<std::uint16_t>(std::lround(v * 65535.0f));
}
}  // namespace

void write_png16(const std::filesystem::path& path, int w, int h, const std::uint16_t* grey) {
  cv::Mat m(h, w, CV_16UC1, const_cast<std::uint16_t*>(grey));
  encode_and_write(path, m);
}

const std::vector<std::string>& aov_names() {
  static const std::vector<std::string> names = {"shadow", "visibility", "distance", "region", "mask"};
  return names;
}

void write_aov(const Frame& f, const std::string& name, const std::filesystem::path& path) {
  const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
  if (name == "shadow" || name == "visibility" || name == "distance") {
    const std::vector<float>& src = name == "shadow" ? f.shadow : name == "visibility" ? f.visibility : f.distance;
    std::vector<std::uint16_t> px(n);
    for (std::size_t i = 0; i < n; ++i) px[i] = f.mask[i] ? to16(src[i]) : 0;
    write_png16(path, f.width, f.height, px.data());
  } else if (name == "region") {
    std::vector<std::uint8_t> px(n, 0);
    for (std::size_t i = 0; i < n; ++i)
      if (f.mask[i]) px[i] = static_cast<std::uint8_t>(std::min(255, f.region(i) * 128));
    write_png(path, f.width, f.height, 1, px.data());
  } else if (name == "mask") {
    std::vector<std::uint8_t> px(n);
    for (std::size_t i = 0; i < n; ++i) px[i] = f.mask[i] ? 255 : 0;
    write_png(path, f.width, f.height, 1, px.data());
  } else {
    throw InputError(fmt::format("unknown AOV '{}': expected one of {}", name, fmt::join(aov_names(), ", ")));
  }
}

void write_composite(const Frame& f, const std::filesystem::path& path) {
  write_png(path, f.width, f.height, 3, f.composite.data());
}

}  // namespace fss
