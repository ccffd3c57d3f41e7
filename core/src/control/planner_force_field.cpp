// Clarke (seed 003) ch. 8 as a planner: drive ahead at a fixed speed, steered
// by the lateral component of the virtual force I/d^3 (eqs. 8.1-8.3) from the
// current intensity image, plus the same law over the local map's obstacle
// cells so that what left the view still pushes. Stop-and-rotate is the
// governor's (PlannerHost), measured from the footprint through the map.
#include <algorithm>
#include <cmath>

#include "sightline/control/planner.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kForceCruiseSpeedMps{"force.cruise_speed_mps"};
const DoubleParam kForceMapGain{"force.map_gain"};
const DoubleParam kForceMaxTurnRadps{"force.max_turn_radps"};
const DoubleParam kForceMinDistanceM{"force.min_distance_m"};
const DoubleParam kForceSteerGain{"force.steer_gain"};


constexpr double kMapRange_m = 1.0;
constexpr int kForceBins = 36;  // 5 deg bins over the front half-plane and beyond, for drawing

class ForceFieldPlanner final : public Planner {
 public:
  void plan(const PlannerInput&, const NavWorld& world, const ParamValues& p, PlannerOutput& out) override {
    // out.force: Clarke's resultant of this frame's intensity image (the host computes it for every planner).
    const double minD = p.get(kForceMinDistanceM);
    double mfx = 0, mfy = 0;
    std::vector<double> bins(kForceBins, 0.0);
    for (const FloorPoint& q : world.obstaclePoints()) {
      const double r = q.range_m();
      // Like the camera's view: what is ahead of the robot's centre pushes (behind it is passed).
      if (r > kMapRange_m || q.x_m < 0) continue;
      const double d = std::max(r, minD), th = q.bearing_rad();
      const double mag = 1.0 / (d * d * d);  // Clarke's I/d^3 with I = 1 per occupied cell
      mfx -= std::cos(th) * mag;
      mfy -= std::sin(th) * mag;
      const int b = std::clamp(static_cast<int>((th + M_PI) / (2 * M_PI) * kForceBins), 0, kForceBins - 1);
      bins[static_cast<size_t>(b)] += mag;
    }
    for (int b = 0; b < kForceBins; ++b)
      if (bins[static_cast<size_t>(b)] > 0)
        out.forces.push_back({-M_PI + (b + 0.5) * 2 * M_PI / kForceBins, bins[static_cast<size_t>(b)]});
    const double maxW = p.get(kForceMaxTurnRadps);
    const double w = p.get(kForceSteerGain) * out.force.fy + p.get(kForceMapGain) * mfy;
    out.desired = {p.get(kForceCruiseSpeedMps), std::clamp(w, -maxW, maxW)};
    out.heading_rad = out.desired.w_radps * 1.0;  // where the steering points after 1 s
  }
};

}  // namespace

PlannerInfo forceFieldPlanner() {
  return {"force_field", "Virtual force field with stop-and-rotate", "Clarke 2010, seed 003 ch. 8",
          [] { return std::make_unique<ForceFieldPlanner>(); }, [] { return forceFieldParams(); }};
}

}  // namespace sightline
