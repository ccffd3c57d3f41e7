#pragma once
// A deterministic wander for data generation (`render`): cruise with a slow
// weave, turn on the spot when the world says the path ahead is blocked. It
// reads the simulated world, so it is a director of recordings, never a
// planner: perception and control do not use it.
#include "sightline/sim/world.hpp"

namespace sightline {

class ScriptedDrive {
 public:
  explicit ScriptedDrive(const sim::Scenario& scenario, double cruise_mps = 0.15);
  Twist command(double t_s, const Pose2D& truePose, bool inCollision);

 private:
  const sim::Scenario* sc_;
  double cruise_;
  double turnDir_ = 1.0;
  double turnUntil_ = -1;
};

}  // namespace sightline
