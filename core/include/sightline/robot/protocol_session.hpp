#pragma once
// A protocol's side of a robot link, as a state machine over bytes with the
// time passed in: no threads, no sockets, so it is testable byte for byte.
// StreamRobotLink drives one over a Transport.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sightline/common/types.hpp"
#include "sightline/robot/robot_link.hpp"
#include "sightline/robot/transport.hpp"

namespace sightline::robot {

class ProtocolSession {
 public:
  virtual ~ProtocolSession() = default;
  virtual std::string name() const = 0;  // "arcos", "line", "rosbridge"
  // A new transport connection: forget everything, start the handshake.
  // The commanded velocity is reset to zero (no stale command replayed).
  virtual void start(double now_s) = 0;
  virtual void onBytes(const std::uint8_t* p, std::size_t n, double now_s) = 0;
  // Periodic (every few tens of ms): handshake retries, keep-alive, polling.
  virtual void tick(double now_s) = 0;
  virtual void setCommand(const Twist& cmd, double now_s) = 0;
  virtual void estop(double now_s) = 0;
  // Leaving: beginClose (e.g. motors off), then ~100 ms later finishClose.
  virtual void beginClose(double now_s) = 0;
  virtual void finishClose(double now_s) = 0;
  // Messages to send, oldest first; one element per packet / message.
  virtual std::vector<Bytes> takeOutgoing() = 0;

  virtual bool ready() const = 0;            // handshake done and the robot reports
  virtual double lastPacket_s() const = 0;   // time of the last valid packet, -1 never
  virtual std::optional<Odometry> odometry() const = 0;
  virtual void fillStatus(RobotStatus& s) const = 0;

  // A serial speed change the session asks for (ARCOS HOSTBAUD). The link
  // applies it to the transport after writing everything queued before it,
  // then reports the outcome with onBaudChanged.
  virtual std::optional<int> takeBaudRequest() { return std::nullopt; }
  virtual void onBaudChanged(int /*baud*/, bool /*ok*/, double /*now_s*/) {}
};

}  // namespace sightline::robot
