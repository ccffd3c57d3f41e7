// Li et al. (seed 001 §IV, Fig. 5 and Fig. 9): find the first obstacle ahead,
// measure the free gaps beside it (between it and the walls / the edge of
// the visual domain), choose the wider gap if it is wider than the robot
// (D_H), and head for the waypoint at the obstacle's depth in the middle of
// that gap. With nothing ahead, follow the nearer wall at d_w = 50 cm
// (Situation 4), or drive straight on. Obstacles come from the local map, so
// those beside the robot (out of view) still narrow the gaps.
#include <algorithm>
#include <cmath>

#include "sightline/control/planner.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kGapCruiseSpeedMps{"gap.cruise_speed_mps"};
const DoubleParam kGapDepthM{"gap.depth_m"};
const DoubleParam kGapDomainM{"gap.domain_m"};
const DoubleParam kGapHalfWidthM{"gap.half_width_m"};
const DoubleParam kGapMaxTurnRadps{"gap.max_turn_radps"};
const DoubleParam kGapWallDistanceM{"gap.wall_distance_m"};
const DoubleParam kGapWallGain{"gap.wall_gain"};
const DoubleParam kPlannerMarginM{"planner.margin_m"};
const DoubleParam kPlannerRobotRadiusM{"planner.robot_radius_m"};
const DoubleParam kPlannerRotateSpeedRadps{"planner.rotate_speed_radps"};


class GapWaypointPlanner final : public Planner {
 public:
  void plan(const PlannerInput&, const NavWorld& world, const ParamValues& p, PlannerOutput& out) override {
    const double dh = 2 * p.get(kPlannerRobotRadiusM) + 2 * p.get(kPlannerMarginM);  // D_H with margin
    const double domain = p.get(kGapDomainM);
    const double cruise = p.get(kGapCruiseSpeedMps);
    const double halfY = p.get(kGapHalfWidthM);
    const auto& pts = world.obstaclePoints();
    // First obstacle: nearest point in the robot's own lane ahead (Li's C_A).
    double xA = domain + 1;
    for (const FloorPoint& q : pts)
      if (q.x_m > 0 && q.x_m < domain && std::abs(q.y_m) < 0.5 * dh) xA = std::min(xA, q.x_m);
    if (xA > domain) {
      wallFollow(world, p, cruise, out);
      return;
    }
    // Lateral profile of everything between the robot and just past the
    // obstacle: free intervals of y are the gaps (D_{C_A W_la}, D_{W_ra C_A}).
    const double res = 0.02, band = xA + p.get(kGapDepthM);
    const int n = static_cast<int>(std::ceil(2 * halfY / res));
    std::vector<char> blocked(static_cast<size_t>(n), 0);
    for (const FloorPoint& q : pts) {
      if (q.x_m < -0.05 || q.x_m > band || std::abs(q.y_m) >= halfY) continue;
      blocked[static_cast<size_t>(std::clamp(static_cast<int>((halfY - q.y_m) / res), 0, n - 1))] = 1;
    }
    int best = -1;
    double bestScore = -1;
    for (int i = 0; i < n;) {
      if (blocked[static_cast<size_t>(i)]) {
        ++i;
        continue;
      }
      int j = i;
      while (j < n && !blocked[static_cast<size_t>(j)]) ++j;
      PlannerGap gap;
      const double yL = halfY - i * res, yR = halfY - j * res;
      gap.width_m = yL - yR;
      gap.depth_m = xA;
      gap.leftBearing_rad = std::atan2(yL, xA);
      gap.rightBearing_rad = std::atan2(yR, xA);
      gap.passable = gap.width_m > dh;
      // Li: the wider gap wins; a small bonus for needing less turn keeps choices stable.
      const double score = gap.width_m - 0.1 * std::abs(0.5 * (yL + yR));
      if (gap.passable && score > bestScore) {
        bestScore = score;
        best = static_cast<int>(out.gaps.size());
      }
      out.gaps.push_back(gap);
      i = j;
    }
    if (best < 0) {
      // No gap wider than the robot: turn toward the wider side in place.
      double wl = 0, wr = 0;
      for (const auto& g : out.gaps) (0.5 * (g.leftBearing_rad + g.rightBearing_rad) > 0 ? wl : wr) += g.width_m;
      out.desired = {0.0, (wl >= wr ? 1.0 : -1.0) * p.get(kPlannerRotateSpeedRadps)};
      out.state = "no gap";
      return;
    }
    PlannerGap& g = out.gaps[static_cast<size_t>(best)];
    g.chosen = true;
    const double yC = 0.5 * (xA * std::tan(g.leftBearing_rad) + xA * std::tan(g.rightBearing_rad));
    out.waypoint = FloorPoint{xA, yC};
    steerTo(*out.waypoint, cruise, p, out);
  }

 private:
  // Pure pursuit toward a robot-frame point: curvature 2y / L^2.
  static void steerTo(const FloorPoint& wp, double v, const ParamValues& p, PlannerOutput& out) {
    const double L2 = std::max(0.05, wp.x_m * wp.x_m + wp.y_m * wp.y_m);
    const double maxW = p.get(kGapMaxTurnRadps);
    const double bearing = wp.bearing_rad();
    // Sharp waypoints: slow down in proportion (cos of the bearing), never backwards.
    const double vv = v * std::max(0.0, std::cos(bearing));
    out.desired = {vv, std::clamp(2 * wp.y_m / L2 * std::max(vv, 0.15), -maxW, maxW)};
    out.heading_rad = bearing;
  }

  // Li's Situation 4: with nothing ahead, keep d_w from the nearer wall (a
  // line fitted to the map's obstacle cells on that side) and run parallel to it.
  static void wallFollow(const NavWorld& world, const ParamValues& p, double cruise, PlannerOutput& out) {
    const double dw = p.get(kGapWallDistanceM);
    double best = 1e9;
    int side = 0;
    double angle = 0;
    for (int s : {1, -1}) {
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
      int cnt = 0;
      for (const FloorPoint& q : world.obstaclePoints()) {
        if (q.x_m < -0.3 || q.x_m > 1.2 || s * q.y_m <= 0.05 || s * q.y_m > 1.5) continue;
        sx += q.x_m, sy += q.y_m, sxx += q.x_m * q.x_m, sxy += q.x_m * q.y_m, ++cnt;
      }
      if (cnt < 8) continue;
      const double den = cnt * sxx - sx * sx;
      const double b = std::abs(den) > 1e-9 ? (cnt * sxy - sx * sy) / den : 0.0;  // y = a + b x
      const double a = (sy - b * sx) / cnt;
      const double dist = std::abs(a) / std::sqrt(1 + b * b);
      if (dist < best) best = dist, side = s, angle = std::atan(b);
    }
    if (side == 0) {
      out.desired = {cruise, 0.0};
      out.state = "straight on";
      return;
    }
    // Steer along the wall, toward it when farther than d_w, away when nearer.
    const double heading = angle + side * std::atan(2.0 * (best - dw));
    const double maxW = p.get(kGapMaxTurnRadps);
    out.desired = {cruise, std::clamp(p.get(kGapWallGain) * heading, -maxW, maxW)};
    out.heading_rad = heading;
    out.waypoint = FloorPoint{0.6 * std::cos(heading), 0.6 * std::sin(heading)};
    out.state = side > 0 ? "wall follow (left)" : "wall follow (right)";
  }
};

}  // namespace

PlannerInfo gapWaypointPlanner() {
  const std::string g = "Gap waypoint (Li et al.)";
  return {"gap_waypoint", "Gap-choosing waypoints with wall following", "Li et al. 2016, seed 001 §IV",
          [] { return std::make_unique<GapWaypointPlanner>(); },
          [g] {
            return std::vector<ParamSpec>{
                {"gap.cruise_speed_mps", "Cruise speed", "m/s", ParamType::Double, 0.4, 0.0, 1.0, 0.01,
                 "Speed toward the waypoint (slower for waypoints off to the side).", g, {}},
                {"gap.domain_m", "Visual domain", "m", ParamType::Double, 1.5, 0.3, 5.0, 0.05,
                 "Depth ahead within which the first obstacle is looked for.", g, {}},
                {"gap.half_width_m", "Domain half width", "m", ParamType::Double, 1.2, 0.2, 3.0, 0.05,
                 "Gaps are measured out to this lateral distance (the edge of the domain bounds a gap "
                 "like a wall, Li Situation 2).", g, {}},
                {"gap.depth_m", "Gap depth", "m", ParamType::Double, 0.3, 0.0, 2.0, 0.05,
                 "Obstacles up to this far beyond the first one also narrow its gaps.", g, {}},
                {"gap.wall_distance_m", "Wall distance d_w", "m", ParamType::Double, 0.5, 0.1, 2.0, 0.05,
                 "Wall following keeps this far from the wall (Li: 50 cm).", g, {}},
                {"gap.wall_gain", "Wall steering gain", "1/s", ParamType::Double, 1.5, 0.0, 10.0, 0.1,
                 "Turn rate per radian of heading error while following a wall.", g, {}},
                {"gap.max_turn_radps", "Maximum turn rate", "rad/s", ParamType::Double, 1.2, 0.0, 5.0, 0.05,
                 "Steering is clamped to this turn rate.", g, {}},
            };
          }};
}

}  // namespace sightline
