// One-Euro filter (Casiez, Roussel, Vogel: "1 Euro Filter: A Simple Speed-based Low-pass
// Filter for Noisy Input in Interactive Systems", CHI 2012) on a camera pose.
//
//   alpha(fc) = 1 / (1 + tau / dt),  tau = 1 / (2 pi fc)
//   dx_hat = lerp(dx_hat, (x - x_hat_prev) / dt, alpha(d_cutoff))
//   fc = min_cutoff + beta * |dx_hat|
//   x_hat = lerp(x_hat_prev, x, alpha(fc))
//
// Applied to tx, ty, tz (metres) and to the rotation's unit quaternion (w, x, y, z; its sign
// flipped to stay in the previous one's hemisphere, renormalised after filtering).
#include <algorithm>
#include <cmath>

#include <glm/gtc/quaternion.hpp>

#include "fss/ar/ar.h"

namespace fss {
namespace {

double alpha(double cutoff, double dt) {
  const double tau = 1.0 / (2.0 * M_PI * cutoff);
  return 1.0 / (1.0 + tau / dt);
}

glm::dquat to_quat(const glm::dvec3& rvec) {
  const double angle = glm::length(rvec);
  if (angle < 1e-12) return glm::dquat(1, 0, 0, 0);
  return glm::angleAxis(angle, rvec / angle);
}

glm::dvec3 to_rvec(const glm::dquat& q) {
  glm::dquat n = glm::normalize(q);
  if (n.w < 0) n = -n;
  const double s = std::sqrt(std::max(0.0, 1.0 - n.w * n.w));
  if (s < 1e-12) return glm::dvec3(0.0);
  const double angle = 2.0 * std::atan2(s, n.w);
  return glm::dvec3(n.x, n.y, n.z) / s * angle;
}

}  // namespace

PoseFilter::PoseFilter(const PoseSmoothing& options) : o_(options) {}

void PoseFilter::reset() { has_ = false; }

void PoseFilter::filter(double t, glm::dvec3& rvec, glm::dvec3& tvec) {
  if (!o_.enabled) return;
  glm::dquat q = to_quat(rvec);
  double x[7] = {tvec.x, tvec.y, tvec.z, q.w, q.x, q.y, q.z};
  if (has_) {
    // q and -q are the same rotation: stay on the side of the previous estimate.
    const double dot = x[3] * x_[3] + x[4] * x_[4] + x[5] * x_[5] + x[6] * x_[6];
    if (dot < 0)
      for (int i = 3; i < 7; ++i) x[i] = -x[i];
  }
  const double dt = t - t_prev_;
  if (!has_ || !(dt > 0)) {
    for (int i = 0; i < 7; ++i) {
      x_[i] = x[i];
      dx_[i] = 0.0;
    }
    has_ = true;
    t_prev_ = t;
    return;
  }
  const double ad = alpha(o_.d_cutoff, dt);
  for (int i = 0; i < 7; ++i) {
    const double dx = (x[i] - x_[i]) / dt;
    dx_[i] += ad * (dx - dx_[i]);
    const double a = alpha(o_.min_cutoff + o_.beta * std::abs(dx_[i]), dt);
    x_[i] += a * (x[i] - x_[i]);
  }
  t_prev_ = t;
  tvec = glm::dvec3(x_[0], x_[1], x_[2]);
  rvec = to_rvec(glm::dquat(x_[3], x_[4], x_[5], x_[6]));
}

}  // namespace fss
