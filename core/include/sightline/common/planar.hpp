#pragma once
// Small plane-geometry helpers (floor plane, metres) used by more than one module.
#include <algorithm>
#include <cmath>

namespace sightline {

// Distance from point p to the segment a-b (a point if a == b).
inline double pointSegmentDistance(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  const double t = len2 > 0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(px - (ax + t * dx), py - (ay + t * dy));
}

}  // namespace sightline
