#include "sightline/sim/direct_link.hpp"

#include <cmath>

namespace sightline::sim {

DirectSimLink::DirectSimLink(std::shared_ptr<Simulation> sim) : sim_(std::move(sim)) {}

bool DirectSimLink::connect(std::string& error) {
  std::lock_guard lk(m_);
  if (!sim_) {
    error = "no simulation to connect to";
    return false;
  }
  if (!connected_) ++epoch_;
  connected_ = true;
  sim_->setCommand(Twist{});
  return true;
}

void DirectSimLink::disconnect() {
  std::lock_guard lk(m_);
  if (connected_ && sim_) sim_->setCommand(Twist{});
  connected_ = false;
}

void DirectSimLink::sendVelocity(const Twist& cmd) {
  std::lock_guard lk(m_);
  if (!connected_ || !std::isfinite(cmd.v_mps) || !std::isfinite(cmd.w_radps)) return;
  sim_->setCommand(cmd);
}

std::optional<Odometry> DirectSimLink::latestOdometry() const {
  std::lock_guard lk(m_);
  if (!connected_) return std::nullopt;
  return sim_->odometry();
}

RobotStatus DirectSimLink::status() const {
  std::lock_guard lk(m_);
  RobotStatus s;
  s.state = connected_ ? LinkState::Connected : LinkState::Disconnected;
  s.robotName = "sightline-sim (direct)";
  s.link = "direct";
  s.lastPacketAge_s = connected_ ? 0 : -1;
  s.battery_v = 13.0;
  s.motorsEnabled = connected_;
  s.odometryStale = !connected_;
  if (sim_) {
    s.collisions = sim_->collisions();
    const BumpState b = sim_->bumpState();
    s.stalled = b.stalled;
    s.bumped = b.bumped();
    s.bumpedFront = b.front;
    s.bumpedRear = b.rear;
  }
  s.connectEpoch = epoch_;
  s.detail = "direct";
  return s;
}

}  // namespace sightline::sim
