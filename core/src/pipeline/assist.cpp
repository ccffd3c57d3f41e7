#include "sightline/pipeline/assist.hpp"

#include <algorithm>
#include <cmath>

namespace sightline {

std::vector<ParamSpec> assistParams() {
  return {
      {"assist.half_width_m", "Corridor half width", "m", ParamType::Double, 0.18, 0.05, 1.0, 0.01,
       "Half the width of the path checked ahead of the robot in assisted mode (robot radius plus a margin).",
       "Assisted driving"},
      {"assist.stop_distance_m", "Stop distance", "m", ParamType::Double, 0.35, 0.05, 2.0, 0.01,
       "Assisted mode allows no forward motion when an obstacle in the corridor is this close.",
       "Assisted driving"},
      {"assist.slow_distance_m", "Slow-down distance", "m", ParamType::Double, 1.0, 0.1, 5.0, 0.05,
       "Assisted mode starts reducing forward speed when an obstacle in the corridor is this close.",
       "Assisted driving"},
  };
}

double assistBrakeScale(const std::vector<FloorContact>& contacts, const ParamValues& p) {
  const double half = p.get("assist.half_width_m");
  const double stop = p.get("assist.stop_distance_m");
  const double slow = std::max(stop + 1e-3, p.get("assist.slow_distance_m"));
  double nearest = INFINITY;
  for (const auto& c : contacts) {
    if (!c.hit || c.point.x_m <= 0 || std::abs(c.point.y_m) > half) continue;
    nearest = std::min(nearest, c.point.x_m);
  }
  if (!std::isfinite(nearest)) return 1.0;
  return std::clamp((nearest - stop) / (slow - stop), 0.0, 1.0);
}

}  // namespace sightline
