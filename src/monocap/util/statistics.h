// Order statistics shared by the modules (no units; values as given).
#pragma once

#include <algorithm>
#include <limits>
#include <vector>

namespace monocap {

// Median of v, reordering v (nth_element); the mean of the two middle
// values for an even count; NaN for no values.
inline double MedianInPlace(std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t n = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + n, v.end());
  double m = v[n];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + n));
  return m;
}

inline double Median(std::vector<double> v) { return MedianInPlace(v); }

}  // namespace monocap
