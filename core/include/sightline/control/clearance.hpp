#pragma once
// What assisted mode needs from a frame to keep its promise: for a fan of
// curvatures, how far the robot's footprint can travel forward and backward
// before it touches something the map holds. The arbiter then limits the
// operator's speed so that the time to contact along the commanded arc never
// falls below a bound and the robot can always stop in the free travel left.
#include <vector>

#include "sightline/common/types.hpp"
#include "sightline/control/nav_world.hpp"

namespace sightline {

struct BrakeRule {
  double stop_m = 0.05;      // free travel kept in reserve (never entered)
  double ttc_s = 0.8;        // minimum time to contact along the commanded arc
  double decel_mps2 = 0.8;   // the robot can always stop within the free travel at this deceleration
};

struct ClearanceEnvelope {
  bool valid = false;
  std::vector<double> curvature_1pm;     // ascending
  std::vector<double> forward_m, backward_m;
  bool rotateClear = true;               // turning in place sweeps nothing (the footprint is clear)
  BrakeRule rule;

  static ClearanceEnvelope fromWorld(const NavWorld& world, double footprintRadius_m, double maxDist_m,
                                     const BrakeRule& rule);
  // Free travel along the arc of `cmd` (interpolated over curvature).
  double freeTravel(const Twist& cmd) const;
  // Largest speed allowed along the arc of `cmd` by the rule.
  double maxSpeed(const Twist& cmd) const;
  // The operator's twist limited so that it stays inside the envelope: the
  // turn rate is kept (turning in place is allowed while rotateClear), the
  // speed is lowered until the resulting arc is safe. Identity when invalid.
  Twist limit(const Twist& op) const;
};

}  // namespace sightline
