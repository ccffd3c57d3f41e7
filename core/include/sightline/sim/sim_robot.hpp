#pragma once
// Differential-drive robot with speed/acceleration limits, collision against
// the world (it stops at contact and counts collisions), and noisy odometry.
#include <random>

#include "sightline/sim/world.hpp"

namespace sightline::sim {

class SimRobot {
 public:
  SimRobot(const World& world, const RobotSpec& spec, const Pose2D& start, std::uint64_t seed = 1);
  void setCommand(const Twist& cmd);  // clamped to the spec's limits
  void step(double dt_s);
  const Pose2D& truePose() const { return pose_; }
  const Pose2D& odomPose() const { return odom_; }
  const Twist& velocity() const { return vel_; }     // actual (after accel limits)
  const Twist& command() const { return cmd_; }
  bool inCollision() const { return colliding_; }
  int collisions() const { return collisions_; }     // count of collision onsets
  const RobotSpec& spec() const { return spec_; }
  double time_s() const { return t_; }
  void resetOdometry();

 private:
  const World* world_;
  RobotSpec spec_;
  Pose2D pose_, odom_;
  Twist cmd_, vel_;
  bool colliding_ = false;
  int collisions_ = 0;
  double t_ = 0;
  std::mt19937_64 rng_;
  double biasV_ = 0, biasW_ = 0;  // per-run odometry scale errors (wheel calibration)
  void advance(double dt_s);
};

// True if a disc of `radius` at (x, y) overlaps any obstacle of the world.
bool discCollides(const World& world, double x_m, double y_m, double radius_m);

}  // namespace sightline::sim
