// Equirectangular panoramas: reading HDR files, the pixel <-> direction mapping of
// fss/environment.h, and perspective views out of a panorama.
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fss/ar/environment.h"
#include "fss/color.h"
#include "fss/error.h"
#include "fss/image.h"
#include "fss/renderer.h"

namespace fss {

namespace {
constexpr float kPi = 3.14159265358979323846f;

}  // namespace

float luminance(const glm::vec3& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

EnvironmentMap load_environment(const std::filesystem::path& file) {
  // Debian's OpenCV reads OpenEXR only when this is set before the first imread.
  setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(fmt::format("{}: environment map not found", file.string()));
  cv::Mat img;
  try {
    check_image_file_dimensions(file);  // before OpenCV allocates what the header claims
    img = cv::imread(file.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception& e) {
    throw InputError(fmt::format("{}: cannot read environment map ({})", file.string(), e.what()));
  }
  if (img.empty())
    throw InputError(fmt::format(
        "{}: cannot read environment map (expected an equirectangular .exr or .hdr)",
        file.string()));
  // EXR and HDR headers are not read by the core's check above; OpenCV's own limit (2^30 pixels) held
  // the decode, the documented one (fss/image.h) holds from here on.
  check_image_dimensions(file.string(), img.cols, img.rows);
  if (img.cols < 2 * img.rows - 2 || img.cols > 2 * img.rows + 2)
    throw InputError(fmt::format(
        "{}: expected an equirectangular panorama twice as wide as high, got {}x{}",
        file.string(), img.cols, img.rows));
  const bool is8 = img.depth() == CV_8U, is16 = img.depth() == CV_16U;
  cv::Mat f;
  img.convertTo(f, CV_32F, is8 ? 1.0 / 255.0 : is16 ? 1.0 / 65535.0 : 1.0);
  if (f.channels() == 1) cv::cvtColor(f, f, cv::COLOR_GRAY2BGR);
  if (f.channels() == 4) cv::cvtColor(f, f, cv::COLOR_BGRA2BGR);
  EnvironmentMap env;
  env.width = f.cols;
  env.height = f.rows;
  env.pixels.resize(static_cast<std::size_t>(f.cols) * f.rows);
  for (int y = 0; y < f.rows; ++y) {
    const cv::Vec3f* row = f.ptr<cv::Vec3f>(y);
    for (int x = 0; x < f.cols; ++x) {
      glm::vec3 c(row[x][2], row[x][1], row[x][0]);
      if (is8 || is16) c = {srgb_to_linear(c.r), srgb_to_linear(c.g), srgb_to_linear(c.b)};
      // Negative or NaN samples (some EXR writers) carry no light.
      for (int k = 0; k < 3; ++k)
        if (!(c[k] >= 0.0f) || !std::isfinite(c[k])) c[k] = 0.0f;
      env.pixels[static_cast<std::size_t>(y) * f.cols + x] = c;
    }
  }
  return env;
}

glm::vec3 equirect_direction(const glm::vec2& p, int width, int height) {
  // In double: rows near the poles lose digits in float.
  constexpr double pi = 3.14159265358979323846;
  const double phi = 2.0 * pi * (static_cast<double>(p.x) / width - 0.5);
  const double th = pi * (0.5 - static_cast<double>(p.y) / height);
  return glm::vec3(glm::dvec3(std::cos(th) * std::cos(phi), std::sin(th), std::cos(th) * std::sin(phi)));
}

glm::vec2 equirect_pixel(const glm::vec3& d, int width, int height) {
  constexpr double pi = 3.14159265358979323846;
  const glm::dvec3 n = glm::normalize(glm::dvec3(d));
  const double phi = std::atan2(n.z, n.x);
  // atan2 of the horizontal length keeps the elevation accurate near the poles (asin does not).
  const double th = std::atan2(n.y, std::sqrt(n.x * n.x + n.z * n.z));
  double u = (phi / (2.0 * pi) + 0.5) * width;
  if (u >= width) u -= width;
  if (u < 0.0) u += width;
  return glm::vec2(glm::dvec2(u, (0.5 - th / pi) * height));
}

namespace {
// Bilinear lookup with the azimuth wrapping around and the poles clamped.
glm::vec3 sample(const EnvironmentMap& env, glm::vec2 p) {
  const float fx = p.x - 0.5f, fy = std::clamp(p.y - 0.5f, 0.0f, env.height - 1.0f);
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  const float ax = fx - x0, ay = fy - y0;
  auto wrap = [&](int x) { return ((x % env.width) + env.width) % env.width; };
  const int y1 = std::min(y0 + 1, env.height - 1);
  const glm::vec3 a = glm::mix(env.at(wrap(x0), y0), env.at(wrap(x0 + 1), y0), ax);
  const glm::vec3 b = glm::mix(env.at(wrap(x0), y1), env.at(wrap(x0 + 1), y1), ax);
  return glm::mix(a, b, ay);
}
}  // namespace

std::vector<std::uint8_t> environment_view(const EnvironmentMap& env, const Camera& camera,
                                           int width, int height, float exposure,
                                           float rotation_deg) {
  glm::mat4 view, proj;
  camera_matrices(camera, width, height, view, proj);
  const glm::mat4 inv = glm::inverse(proj * view);
  // The panorama turned by +rotation shows at d what it had at R(-rotation) d.
  const glm::mat3 unrotate = glm::mat3(
      glm::rotate(glm::mat4(1.0f), glm::radians(-rotation_deg), glm::vec3(0.0f, 1.0f, 0.0f)));
  const float gain = std::exp2(exposure);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * height * 3);
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      for (int x = 0; x < width; ++x) {
        const float nx = 2.0f * (x + 0.5f) / width - 1.0f, ny = 1.0f - 2.0f * (y + 0.5f) / height;
        glm::vec4 a = inv * glm::vec4(nx, ny, -1.0f, 1.0f), b = inv * glm::vec4(nx, ny, 1.0f, 1.0f);
        const glm::vec3 d = unrotate * glm::normalize(glm::vec3(b) / b.w - glm::vec3(a) / a.w);
        const glm::vec3 c = sample(env, equirect_pixel(d, env.width, env.height)) * gain;
        std::uint8_t* px = out.data() + (static_cast<std::size_t>(y) * width + x) * 3;
        for (int k = 0; k < 3; ++k)
          px[k] = static_cast<std::uint8_t>(std::lround(linear_to_srgb(c[k]) * 255.0f));
      }
    }
  });
  return out;
}

}  // namespace fss
