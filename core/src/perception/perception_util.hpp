#pragma once
// Small helpers shared by the perception sources (not public API).
#include <algorithm>

namespace sightline::detail {

// Linear ramp from 0 at x = lo with slope `inv` (1 / width), clamped to [0,1];
// inv = 0 is a hard step: 1 where x > lo.
inline float ramp(float x, float lo, float inv) {
  if (inv == 0.0f) return x > lo ? 1.0f : 0.0f;
  return std::clamp((x - lo) * inv, 0.0f, 1.0f);
}

}  // namespace sightline::detail
