#pragma once
// Summary statistics shared by the measuring tools (fss eval, fss bench).
#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

namespace fss {

// The median of `v`: the middle value, or the mean of the two middle values for an even
// count. Empty input has no median and gives NaN (a "nan" in a CSV, never a plausible time).
inline double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto h = static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), v.begin() + h, v.end());
  const double hi = v[static_cast<std::size_t>(h)];
  if (v.size() % 2 == 1) return hi;
  // nth_element leaves the lower half in front, in no order: its largest is the other middle.
  return 0.5 * (*std::max_element(v.begin(), v.begin() + h) + hi);
}

}  // namespace fss
