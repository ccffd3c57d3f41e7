#pragma once
// What the rest of Sightline sees of a robot: send a velocity, read odometry
// and health. Implementations: the simulator directly (sim::DirectSimLink),
// and protocol codecs over transports (ARCOS, line protocol, rosbridge).
// Thread-safe: any thread may call any method.
#include <cstdint>
#include <optional>
#include <string>

#include "sightline/common/types.hpp"

namespace sightline {

enum class LinkState { Disconnected, Connecting, Connected, Lost };
const char* toString(LinkState s);

struct RobotStatus {
  LinkState state = LinkState::Disconnected;
  std::string robotName;       // e.g. "MobileSim", "sightline-sim"
  std::string error;           // last error, human readable
  double lastPacketAge_s = -1; // seconds since the last packet from the robot (-1 = never)
  double battery_v = 0;
  bool motorsEnabled = false;
  bool stalled = false;
  bool bumped = false;
  bool bumpedFront = false, bumpedRear = false;  // which bumper (bumped = either); issue 10's back-off
  int collisions = 0;          // simulator only
  // Added with the link layer (issue 3):
  std::string robotClass, robotSubclass;  // from the ARCOS SYNC2 reply
  bool estopped = false;
  bool odometryStale = true;   // no odometry within the lost timeout: velocity is reported as zero
  // Incremented each time the link becomes Connected (first connect and every
  // reconnection). A change means "forget commands": nothing moves until the
  // operator or the autonomous mode commands again (see Arbiter::forgetCommands).
  std::uint64_t connectEpoch = 0;
  int reconnects = 0;          // successful reconnections after a loss
  std::string detail;          // protocol phase, e.g. "arcos ready"
  std::string link;            // the link URI / description
  int watchdog_ms = -1;        // the robot's watchdog time from its config packet (-1 = not reported)
  int serialBaud = 0;          // current serial speed after any HOSTBAUD switch (0 = not serial)
};

class RobotLink {
 public:
  virtual ~RobotLink() = default;
  virtual bool connect(std::string& error) = 0;
  virtual void disconnect() = 0;
  virtual void sendVelocity(const Twist& cmd) = 0;
  virtual std::optional<Odometry> latestOdometry() const = 0;
  virtual RobotStatus status() const = 0;
  // Stop at maximum deceleration (ARCOS ESTOP); the default sends zero velocity.
  virtual void estop() { sendVelocity(Twist{}); }
};

}  // namespace sightline
