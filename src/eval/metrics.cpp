// Image metrics on shadow AOVs (fss/eval.h).
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "fss/error.h"
#include "fss/tools/eval.h"

namespace fss {

double rmse(const std::vector<float>& a, const std::vector<float>& b,
            const std::vector<std::uint8_t>& mask) {
  if (a.size() != b.size() || (!mask.empty() && mask.size() != a.size()))
    throw InputError(fmt::format("rmse: images of {} and {} pixels", a.size(), b.size()));
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!mask.empty() && !mask[i]) continue;
    double d = double(a[i]) - double(b[i]);
    sum += d * d;
    ++n;
  }
  return n ? std::sqrt(sum / n) : 0.0;
}

double ssim(const std::vector<float>& a, const std::vector<float>& b, int w, int h,
            const std::vector<std::uint8_t>& mask) {
  const std::size_t N = static_cast<std::size_t>(w) * h;
  if (a.size() != N || b.size() != N || (!mask.empty() && mask.size() != N))
    throw InputError(fmt::format("ssim: expected {} x {} images", w, h));
  // Wang et al. 2004, eq. 13 with local statistics from an 11x11 Gaussian window (sigma 1.5).
  const double C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
  cv::Mat x(h, w, CV_64F), y(h, w, CV_64F);
  for (std::size_t i = 0; i < N; ++i) {
    x.at<double>(static_cast<int>(i)) = a[i];
    y.at<double>(static_cast<int>(i)) = b[i];
  }
  auto blur = [](const cv::Mat& m) {
    cv::Mat o;
    cv::GaussianBlur(m, o, cv::Size(11, 11), 1.5, 1.5, cv::BORDER_REFLECT);
    return o;
  };
  cv::Mat mx = blur(x), my = blur(y);
  cv::Mat sxx = blur(x.mul(x)) - mx.mul(mx), syy = blur(y.mul(y)) - my.mul(my),
          sxy = blur(x.mul(y)) - mx.mul(my);
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < N; ++i) {
    if (!mask.empty() && !mask[i]) continue;
    const int k = static_cast<int>(i);
    const double ux = mx.at<double>(k), uy = my.at<double>(k);
    const double s = ((2 * ux * uy + C1) * (2 * sxy.at<double>(k) + C2)) /
                     ((ux * ux + uy * uy + C1) * (sxx.at<double>(k) + syy.at<double>(k) + C2));
    sum += s;
    ++n;
  }
  return n ? sum / n : 1.0;
}

ShadowMetrics compare_shadow(const Frame& ref, const std::vector<float>& shadow) {
  const std::size_t N = ref.shadow.size();
  if (shadow.size() != N)
    throw InputError(fmt::format("compare: reference has {} pixels, test {}", N, shadow.size()));
  const bool split = !ref.receiver.empty();
  if (split && ref.receiver.size() != N)
    throw InputError(fmt::format("compare: reference has {} pixels but a receiver mask of {}", N,
                                 ref.receiver.size()));
  ShadowMetrics m;
  // Squared-error sums: [0] all, [1] receiver, [2] objects; each for all pixels and penumbra.
  double sum[3] = {}, psum[3] = {};
  std::size_t n[3] = {}, pn[3] = {};
  std::vector<float> a(N, 0.0f), b(N, 0.0f);
  // Pixels within kFarFromPenumbra (Chebyshev distance) of a reference penumbra pixel.
  const int W = ref.width, H = ref.height, R = ShadowMetrics::kFarFromPenumbra;
  std::vector<std::uint8_t> near(N, 0);
  if (static_cast<std::size_t>(W) * H == N)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * W + x;
        if (!ref.mask[i] || !(ref.shadow[i] > 0.0f && ref.shadow[i] < 1.0f)) continue;
        for (int v = std::max(y - R, 0); v <= std::min(y + R, H - 1); ++v)
          for (int u = std::max(x - R, 0); u <= std::min(x + R, W - 1); ++u)
            near[static_cast<std::size_t>(v) * W + u] = 1;
      }
  double far[3] = {};
  for (std::size_t i = 0; i < N; ++i) {
    if (!ref.mask[i]) continue;
    a[i] = ref.shadow[i];
    b[i] = shadow[i];
    const double d = double(shadow[i]) - double(ref.shadow[i]);
    const bool penumbra = ref.shadow[i] > 0.0f && ref.shadow[i] < 1.0f;
    m.max_error = std::max(m.max_error, std::abs(d));
    const int part = split ? (ref.receiver[i] ? 1 : 2) : -1;
    for (int k = 0; k < 3; ++k) {
      if (k != 0 && k != part) continue;
      if (!penumbra && !near[i]) far[k] = std::max(far[k], std::abs(d));
      sum[k] += d * d;
      ++n[k];
      if (penumbra) {
        psum[k] += d * d;
        ++pn[k];
      }
    }
  }
  auto root = [](double s, std::size_t c) { return c ? std::sqrt(s / c) : 0.0; };
  m.pixels = n[0];
  m.penumbra_pixels = pn[0];
  m.rmse = root(sum[0], n[0]);
  m.penumbra_rmse = root(psum[0], pn[0]);
  RegionErrors* parts[3] = {nullptr, &m.receiver, &m.object};
  m.far_max_error = far[0];
  for (int k = 1; k < 3; ++k) *parts[k] = {root(sum[k], n[k]), root(psum[k], pn[k]), n[k], pn[k], far[k]};
  m.ssim = ssim(a, b, ref.width, ref.height, ref.mask);
  return m;
}

ShadowMetrics reference_noise(const Frame& a, const Frame& b) {
  ShadowMetrics m = compare_shadow(a, b);
  const double k = 1.0 / std::sqrt(2.0);
  m.rmse *= k;
  m.penumbra_rmse *= k;
  for (RegionErrors* r : {&m.receiver, &m.object}) {
    r->rmse *= k;
    r->penumbra_rmse *= k;
  }
  return m;
}

ShadowMetrics compare_shadow(const Frame& ref, const Frame& test) {
  if (test.width != ref.width || test.height != ref.height)
    throw InputError(fmt::format("compare: reference is {}x{}, test {}x{}", ref.width, ref.height,
                                 test.width, test.height));
  return compare_shadow(ref, test.shadow);
}

}  // namespace fss
