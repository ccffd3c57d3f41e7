#pragma once
// Order statistics shared by the evaluation, the report and the CLI summaries
// (one implementation, so every median in the project means the same thing).
#include <algorithm>
#include <cmath>
#include <vector>

namespace sightline {

// The q-quantile (0 <= q <= 1, clamped) of v by nearest rank: the element at
// index round(q * (n - 1)) of the sorted values; NaN for an empty vector.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  const size_t k = static_cast<size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// quantile(v, 0.5): for an even count the upper of the two middle values.
inline double median(std::vector<double> v) { return quantile(std::move(v), 0.5); }

}  // namespace sightline
