#pragma once
// Fixed-rate control loop (default 20 Hz), independent of the frame rate:
// arbitration, safety and sending. Owns the Arbiter; all methods thread-safe.
// Each tick reads the link's bump / stall flags: in autonomous mode a contact
// starts the bump recovery (back off, turn away toward the freer side of the
// latest frame's map) instead of pushing on; in assisted mode forward motion
// is refused while in contact.
#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include "sightline/control/arbiter.hpp"
#include "sightline/control/bump_recovery.hpp"
#include "sightline/pipeline/frame_result.hpp"
#include "sightline/robot/odometry_buffer.hpp"
#include "sightline/robot/robot_link.hpp"

namespace sightline {

class ControlLoop {
 public:
  explicit ControlLoop(double rate_hz = 20.0);
  ~ControlLoop();  // stops (sending one zero command) and joins
  void setLink(std::shared_ptr<RobotLink> link);  // nullptr = no robot
  std::shared_ptr<RobotLink> link() const;
  void start();
  void stop();

  void setMode(DriveMode m);
  DriveMode mode() const;
  void operatorCommand(const Twist& t);  // stamped now
  void operatorCommand(const Twist& t, double now_s);  // stamped by the caller's clock (simulated time)
  void engageEstop();
  EstopState releaseEstop();  // see Arbiter::releaseEstop (deadman re-arm)
  bool estopped() const;
  EstopState estopState() const;
  BumpRecovery::Phase recoveryPhase() const;
  int recoveries() const;
  void setLimits(const Arbiter::Limits& l);
  // Feed each FrameResult: its planner command and clearance envelope, stamped with the frame time.
  void perceptionResult(const FrameResult& r);

  ArbiterOutput lastOutput() const;
  // The link's odometry, sampled every tick, interpolated to `t_s` (a frame's
  // capture time); nullopt when there is none near that time.
  std::optional<Odometry> odometryAt(double t_s) const;
  // One tick by hand (tests): arbitrate at `now_s` and send.
  ArbiterOutput tick(double now_s);

 private:
  void run();
  double period_s_;
  mutable std::mutex m_;
  Arbiter arbiter_;
  std::shared_ptr<RobotLink> link_;
  ArbiterOutput last_;
  BumpRecovery recovery_;
  int turnAway_ = 1;  // freer side from the latest frame
  bool assistContact_ = false;  // assisted: touched something; forward refused until the operator lets go
  std::uint64_t lastEpoch_ = 0;
  robot::OdometryBuffer odometry_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

}  // namespace sightline
