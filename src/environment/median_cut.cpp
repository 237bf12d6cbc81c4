// Median-cut light probe sampling: Debevec, "A median cut algorithm for light probe sampling",
// SIGGRAPH 2005 poster / 2008 tech report. Regions of equal energy from a summed-area table of
// luminance times each pixel's solid angle.
#include <algorithm>
#include <cmath>

#include "environment/pixel_solid_angle.h"
#include "fss/ar/environment.h"

namespace fss {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Summed-area table S(x, y) = sum over [0, x) x [0, y), (W + 1) x (H + 1).
struct Sat {
  int w = 0, h = 0;
  std::vector<double> s;
  double at(int x, int y) const { return s[static_cast<std::size_t>(y) * (w + 1) + x]; }
  double sum(int x0, int y0, int x1, int y1) const {
    return at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0);
  }
};

// The cut c in (lo, hi) whose lower part's energy is closest to half of the region's.
template <class F>
int median_split(int lo, int hi, F lower_energy) {
  const double half = 0.5 * lower_energy(hi);
  int a = lo + 1, b = hi - 1;
  if (!(half > 0.0)) return (lo + hi) / 2;  // no energy: cut in the middle
  while (a < b) {  // first c with lower_energy(c) >= half
    const int m = (a + b) / 2;
    if (lower_energy(m) >= half) b = m; else a = m + 1;
  }
  if (a > lo + 1 && half - lower_energy(a - 1) < lower_energy(a) - half) --a;
  return a;
}
}  // namespace

std::vector<MedianCutRegion> median_cut(const EnvironmentMap& env, int levels) {
  const int W = env.width, H = env.height;
  Sat sat{W, H, std::vector<double>(static_cast<std::size_t>(W + 1) * (H + 1), 0.0)};
  std::vector<double> omega(H);
  for (int y = 0; y < H; ++y) {
    omega[y] = detail::pixel_solid_angle(y, W, H);
    double row = 0.0;
    for (int x = 0; x < W; ++x) {
      row += luminance(env.at(x, y)) * omega[y];
      sat.s[static_cast<std::size_t>(y + 1) * (W + 1) + x + 1] = sat.at(x + 1, y) + row;
    }
  }
  struct Rect { int x0, y0, x1, y1; };
  std::vector<Rect> regions{{0, 0, W, H}};
  for (int level = 0; level < levels; ++level) {
    std::vector<Rect> next;
    next.reserve(regions.size() * 2);
    for (const Rect& r : regions) {
      const int w = r.x1 - r.x0, h = r.y1 - r.y0;
      // The width on the sphere shrinks with cos(latitude): compare it at the region's centre.
      const double lat = kPi * (0.5 - 0.5 * (r.y0 + r.y1) / H);
      const double w_on_sphere = w * std::cos(lat) * (2.0 * kPi / W), h_on_sphere = h * kPi / H;
      bool split_x = w_on_sphere >= h_on_sphere;
      if (w < 2) split_x = false;
      if (h < 2 && w >= 2) split_x = true;
      if (w < 2 && h < 2) { next.push_back(r); continue; }
      if (split_x) {
        const int c = median_split(r.x0, r.x1, [&](int x) { return sat.sum(r.x0, r.y0, x, r.y1); });
        next.push_back({r.x0, r.y0, c, r.y1});
        next.push_back({c, r.y0, r.x1, r.y1});
      } else {
        const int c = median_split(r.y0, r.y1, [&](int y) { return sat.sum(r.x0, r.y0, r.x1, y); });
        next.push_back({r.x0, r.y0, r.x1, c});
        next.push_back({r.x0, c, r.x1, r.y1});
      }
    }
    regions.swap(next);
  }
  std::vector<MedianCutRegion> out;
  out.reserve(regions.size());
  for (const Rect& r : regions) {
    MedianCutRegion m;
    m.x0 = r.x0; m.y0 = r.y0; m.x1 = r.x1; m.y1 = r.y1;
    glm::dvec2 c(0.0);
    for (int y = r.y0; y < r.y1; ++y) {
      for (int x = r.x0; x < r.x1; ++x) {
        const glm::vec3& px = env.at(x, y);
        const double e = luminance(px) * omega[y];
        m.energy += e;
        m.rgb += glm::dvec3(px) * omega[y];
        c += e * glm::dvec2(x + 0.5, y + 0.5);
      }
      m.solid_angle += omega[y] * (r.x1 - r.x0);
    }
    m.centroid = m.energy > 0.0 ? glm::vec2(c / m.energy)
                                : glm::vec2(0.5f * (r.x0 + r.x1), 0.5f * (r.y0 + r.y1));
    out.push_back(m);
  }
  return out;
}

}  // namespace fss
