#pragma once
// Differential-drive robot with speed/acceleration limits, collision against
// the world and its moving obstacles (it stops at contact and counts
// collisions), bump/stall sensing, and noisy odometry.
#include <random>

#include "sightline/sim/movers.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::sim {

// What the robot's bumper ring and motor controller sense. `stalled`: the
// wheels pushed against an obstacle; `front` / `rear`: the bumper on that half
// is pressed (the robot is touching something ahead of / behind its axle).
// Each is held for a short time after the event so that a 10 Hz status packet
// cannot miss a brief bump.
struct BumpState {
  bool stalled = false, front = false, rear = false;
  bool bumped() const { return front || rear; }
};

class SimRobot {
 public:
  // Within this distance of an obstacle after a collision the robot is "in contact".
  static constexpr double kContact_m = 0.005;
  static constexpr double kBumpHold_s = 0.15;

  SimRobot(const World& world, const RobotSpec& spec, const Pose2D& start, std::uint64_t seed = 1);
  void setCommand(const Twist& cmd);  // clamped to the spec's limits
  void step(double dt_s);             // steps the moving obstacles too
  const Pose2D& truePose() const { return pose_; }
  const Pose2D& odomPose() const { return odom_; }
  const Twist& velocity() const { return vel_; }     // actual (after accel limits)
  const Twist& command() const { return cmd_; }
  // The last substep's motion was blocked (or a mover hit the robot): the motors stall.
  bool inCollision() const { return colliding_; }
  // Touching an obstacle since a collision (until the robot is kContact_m clear of it).
  bool inContact() const { return contact_; }
  int collisions() const { return collisions_; }     // count of contact onsets
  double contactTime_s() const { return contactTime_s_; }  // total time in contact
  BumpState bumpState() const;
  const RobotSpec& spec() const { return spec_; }
  const MovingObstacles& movers() const { return movers_; }
  double time_s() const { return t_; }
  void resetOdometry();

 private:
  const World* world_;
  RobotSpec spec_;
  MovingObstacles movers_;
  Pose2D pose_, odom_;
  Twist cmd_, vel_;
  bool colliding_ = false, contact_ = false;
  int collisions_ = 0;
  double contactTime_s_ = 0;
  double lastStall_s_ = -1e9, lastContact_s_ = -1e9;
  bool contactFront_ = true;
  double t_ = 0;
  std::mt19937_64 rng_;
  double biasV_ = 0, biasW_ = 0;  // per-run odometry scale errors (wheel calibration)
  void advance(double dt_s);
  bool blocked(const Pose2D& p) const;
  void updateContact(bool hit, bool stalled, double dt);
  void integrateOdometry(double ds, double dth);
};

// True if a disc of `radius` at (x, y) overlaps any static obstacle of the world.
bool discCollides(const World& world, double x_m, double y_m, double radius_m);

}  // namespace sightline::sim
