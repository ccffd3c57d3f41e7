#pragma once
// A RobotLink straight onto a Simulation in the same process, no network:
// for tests and as a fallback when the loopback server cannot start. It does
// not step the physics (whoever owns the Simulation does). Odometry times
// are the simulation's clock.
#include <atomic>
#include <memory>
#include <mutex>

#include "sightline/robot/robot_link.hpp"
#include "sightline/sim/simulation.hpp"

namespace sightline::sim {

class DirectSimLink : public RobotLink {
 public:
  explicit DirectSimLink(std::shared_ptr<Simulation> sim);
  bool connect(std::string& error) override;
  void disconnect() override;  // leaves the robot stopped
  void sendVelocity(const Twist& cmd) override;
  std::optional<Odometry> latestOdometry() const override;
  RobotStatus status() const override;

 private:
  std::shared_ptr<Simulation> sim_;
  mutable std::mutex m_;
  bool connected_ = false;
  std::uint64_t epoch_ = 0;
};

}  // namespace sightline::sim
