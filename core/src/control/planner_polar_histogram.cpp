// Bonin-Font & Ortiz (seed 004 §3-4): a polar histogram of obstacle-to-floor
// contact points over a semicircular region of interest (radius 1.5 m)
// centred on the robot; sectors holding contacts are forbidden, and the robot
// steers to the centre of the widest obstacle-free run of sectors. The points
// are the local map's obstacle cells (this frame's contacts are in it, and so
// is what left the view); each point also forbids the sectors within the
// robot's radius of it (the footprint, as in the Vector Field Histogram the
// paper builds on). A sector the map knows nothing about is not a way to go.
#include <algorithm>
#include <cmath>

#include "sightline/control/planner.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kPlannerMarginM{"planner.margin_m"};
const DoubleParam kPlannerRobotRadiusM{"planner.robot_radius_m"};
const DoubleParam kPlannerRotateSpeedRadps{"planner.rotate_speed_radps"};
const DoubleParam kPolarCruiseSpeedMps{"polar.cruise_speed_mps"};
const DoubleParam kPolarMaxCount{"polar.max_count"};
const DoubleParam kPolarMaxTurnRadps{"polar.max_turn_radps"};
const DoubleParam kPolarRadiusM{"polar.radius_m"};
const DoubleParam kPolarSectorDeg{"polar.sector_deg"};
const DoubleParam kPolarSteerGain{"polar.steer_gain"};


class PolarHistogramPlanner final : public Planner {
 public:
  void reset() override { lastTarget_rad_ = 0; }

  void plan(const PlannerInput&, const NavWorld& world, const ParamValues& p, PlannerOutput& out) override {
    const double roi = p.get(kPolarRadiusM);
    const double width = p.get(kPolarSectorDeg) * M_PI / 180.0;
    const double radius = p.get(kPlannerRobotRadiusM) + p.get(kPlannerMarginM);
    const int n = std::max(3, static_cast<int>(std::round(M_PI / width)));
    const double w = M_PI / n;
    out.sectors.assign(static_cast<size_t>(n), {});
    for (int i = 0; i < n; ++i) {
      auto& s = out.sectors[static_cast<size_t>(i)];
      s.from_rad = -M_PI / 2 + i * w;  // right to left
      s.to_rad = s.from_rad + w;
      s.range_m = roi;
    }
    for (const FloorPoint& q : world.obstaclePoints()) {
      const double r = q.range_m();
      if (r > roi || q.x_m < -radius) continue;
      const double b = q.bearing_rad();
      // Enlarged by the footprint: the point forbids every bearing within asin(R / r) of it.
      const double half = r <= radius ? M_PI / 2 : std::asin(radius / r);
      const int lo = static_cast<int>(std::floor((b - half + M_PI / 2) / w));
      const int hi = static_cast<int>(std::floor((b + half + M_PI / 2) / w));
      for (int i = std::max(0, lo); i <= std::min(n - 1, hi); ++i) {
        auto& s = out.sectors[static_cast<size_t>(i)];
        s.count += 1;
        s.range_m = std::min(s.range_m, r);
      }
    }
    const double minCount = p.get(kPolarMaxCount);
    const double knownLen = std::min(roi, 0.8);
    for (auto& s : out.sectors) {
      const double c = 0.5 * (s.from_rad + s.to_rad);
      // Free: no contacts in the ROI, and the map has seen floor along the sector's centre ray.
      int seen = 0, total = 0;
      for (double d = radius; d <= knownLen; d += 0.04, ++total) seen += world.isFree(d * std::cos(c), d * std::sin(c));
      s.free = s.count <= minCount && total > 0 && seen >= 0.3 * total;
    }
    // Widest run of free sectors (ties: the run holding the previous target, then the one nearer ahead).
    int bestLo = -1, bestHi = -1;
    double bestScore = -1e9;
    for (int i = 0; i < n;) {
      if (!out.sectors[static_cast<size_t>(i)].free) {
        ++i;
        continue;
      }
      int j = i;
      while (j + 1 < n && out.sectors[static_cast<size_t>(j + 1)].free) ++j;
      const double from = out.sectors[static_cast<size_t>(i)].from_rad, to = out.sectors[static_cast<size_t>(j)].to_rad;
      const bool holdsLast = lastTarget_rad_ >= from && lastTarget_rad_ <= to;
      const double score = (to - from) + (holdsLast ? 1.5 * w : 0.0) - 0.05 * std::abs(0.5 * (from + to));
      if (score > bestScore) bestScore = score, bestLo = i, bestHi = j;
      i = j + 1;
    }
    const double rot = p.get(kPlannerRotateSpeedRadps);
    if (bestLo < 0) {
      // Nothing free and known: turn in place toward the side with fewer contacts.
      double l = 0, r = 0;
      for (const auto& s : out.sectors) (s.from_rad >= 0 ? l : r) += s.count;
      out.desired = {0.0, (l <= r ? 1.0 : -1.0) * rot};
      out.heading_rad = l <= r ? M_PI / 2 : -M_PI / 2;
      return;
    }
    const double target = 0.5 * (out.sectors[static_cast<size_t>(bestLo)].from_rad +
                                 out.sectors[static_cast<size_t>(bestHi)].to_rad);
    lastTarget_rad_ = target;
    out.heading_rad = target;
    const double maxW = p.get(kPolarMaxTurnRadps);
    const double wcmd = std::clamp(p.get(kPolarSteerGain) * target, -maxW, maxW);
    // Far off the heading: turn first; otherwise drive, slower the more it turns.
    const double v = std::abs(target) > 1.0 ? 0.0 : p.get(kPolarCruiseSpeedMps) * std::cos(target);
    out.desired = {v, wcmd};
  }

 private:
  double lastTarget_rad_ = 0;
};

}  // namespace

PlannerInfo polarHistogramPlanner() {
  const std::string g = "Polar histogram (Bonin-Font & Ortiz)";
  return {"polar_histogram", "Polar histogram, widest free sector", "Bonin-Font & Ortiz, seed 004 §3",
          [] { return std::make_unique<PolarHistogramPlanner>(); },
          [g] {
            return std::vector<ParamSpec>{
                {"polar.radius_m", "ROI radius", "m", ParamType::Double, 1.5, 0.3, 5.0, 0.05,
                 "Radius of the semicircular region of interest (the paper: 1.5 m).", g, {}},
                {"polar.sector_deg", "Sector width", "deg", ParamType::Double, 5.0, 1.0, 30.0, 0.5,
                 "Angular width of one histogram sector.", g, {}},
                {"polar.max_count", "Free below", "points", ParamType::Double, 0.0, 0.0, 50.0, 1.0,
                 "A sector with more obstacle points than this is forbidden.", g, {}},
                {"polar.cruise_speed_mps", "Cruise speed", "m/s", ParamType::Double, 0.4, 0.0, 1.0, 0.01,
                 "Forward speed toward a target straight ahead (times the cosine of its bearing).", g, {}},
                {"polar.steer_gain", "Steering gain", "1/s", ParamType::Double, 1.5, 0.0, 10.0, 0.1,
                 "Turn rate per radian of target bearing.", g, {}},
                {"polar.max_turn_radps", "Maximum turn rate", "rad/s", ParamType::Double, 1.2, 0.0, 5.0, 0.05,
                 "Steering is clamped to this turn rate.", g, {}},
            };
          }};
}

}  // namespace sightline
