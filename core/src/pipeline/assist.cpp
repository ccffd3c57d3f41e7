#include "sightline/pipeline/assist.hpp"

#include <algorithm>
#include <cmath>

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kAssistDecelMps2{"assist.decel_mps2"};
const DoubleParam kAssistHalfWidthM{"assist.half_width_m"};
const DoubleParam kAssistSlowDistanceM{"assist.slow_distance_m"};
const DoubleParam kAssistStopDistanceM{"assist.stop_distance_m"};
const DoubleParam kAssistTtcS{"assist.ttc_s"};
}  // namespace

std::vector<ParamSpec> assistParams() {
  const std::string g = "Assisted driving";
  return {
      {"assist.half_width_m", "Footprint radius", "m", ParamType::Double, 0.16, 0.05, 1.0, 0.01,
       "Radius swept along the commanded arc in assisted mode (robot radius plus a margin).", g, {}},
      {"assist.stop_distance_m", "Reserve", "m", ParamType::Double, 0.12, 0.0, 2.0, 0.01,
       "Free travel of the footprint that is never entered: motion along an arc stops this far short of "
       "the first obstacle the map holds on it. A floor contact is where an obstacle's silhouette meets the "
       "floor; what overhangs it is nearer: a ball's front by about 0.8 of its radius from a camera 0.2 m "
       "high (9 cm for the 11 cm balls of the simulator). With 0.04, 10 of run-report's 100 assisted runs "
       "touched a ball or a cylinder, creeping up to it after its base had gone under the image; 0.08: 4; "
       "0.12: none.",
       g, {}},
      {"assist.slow_distance_m", "Slow-down distance", "m", ParamType::Double, 1.0, 0.1, 5.0, 0.05,
       "Free travel straight ahead below which the shown brake factor falls below 1.", g, {}},
      {"assist.ttc_s", "Time to contact", "s", ParamType::Double, 0.8, 0.1, 5.0, 0.05,
       "Along the commanded arc the operator's speed is limited so that contact is never nearer than "
       "this in time.", g, {}},
      {"assist.decel_mps2", "Braking deceleration", "m/s²", ParamType::Double, 0.8, 0.05, 5.0, 0.05,
       "The speed allowed can always stop within the free travel at this deceleration.", g, {}},
  };
}

BrakeRule assistBrakeRule(const ParamValues& p) {
  BrakeRule r;
  r.stop_m = p.get(kAssistStopDistanceM);
  r.ttc_s = p.get(kAssistTtcS);
  r.decel_mps2 = p.get(kAssistDecelMps2);
  return r;
}

ClearanceEnvelope assistEnvelope(const NavWorld& world, const ParamValues& p) {
  return ClearanceEnvelope::fromWorld(world, p.get(kAssistHalfWidthM),
                                      std::max(1.5, p.get(kAssistSlowDistanceM)), assistBrakeRule(p));
}

double assistBrakeScale(const ClearanceEnvelope& e, const ParamValues& p) {
  if (!e.valid) return 1.0;
  const double stop = p.get(kAssistStopDistanceM);
  const double slow = std::max(stop + 1e-3, p.get(kAssistSlowDistanceM));
  return std::clamp((e.freeTravel(Twist{1.0, 0.0}) - stop) / (slow - stop), 0.0, 1.0);
}

}  // namespace sightline
