#include "sightline/eval/scripted_drive.hpp"

#include <cmath>

#include "sightline/sim/sim_robot.hpp"

namespace sightline {

ScriptedDrive::ScriptedDrive(const sim::Scenario& scenario, double cruise_mps) : sc_(&scenario), cruise_(cruise_mps) {}

Twist ScriptedDrive::command(double t_s, const Pose2D& p, bool inCollision) {
  const double r = sc_->robot.radius_m;
  const double look = 0.35;
  const bool blocked = inCollision ||
                       sim::discCollides(sc_->world, p.x_m + look * std::cos(p.theta_rad),
                                         p.y_m + look * std::sin(p.theta_rad), r * 1.1);
  if (blocked && t_s >= turnUntil_) {
    // Turn toward the side with more room, for at least half a second.
    const double side = look * 0.7;
    const bool leftFree = !sim::discCollides(sc_->world, p.x_m + side * std::cos(p.theta_rad + 0.9),
                                             p.y_m + side * std::sin(p.theta_rad + 0.9), r);
    turnDir_ = leftFree ? 1.0 : -1.0;
    turnUntil_ = t_s + 0.5;
  }
  if (t_s < turnUntil_ || blocked) return {0.0, 0.8 * turnDir_};
  return {cruise_, 0.35 * std::sin(0.4 * t_s)};
}

}  // namespace sightline
