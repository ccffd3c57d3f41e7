#pragma once
// ros_arduino_bridge line protocol (shared/PROTOCOLS.md §3): one ASCII letter
// and up to two arguments ended by CR; replies are lines ended by CR LF.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sightline/robot/protocol_session.hpp"

namespace sightline::robot {

struct LineConfig {
  double wheelRadius_m = 0.035;
  double trackWidth_m = 0.20;    // distance between the wheels
  int ticksPerRev = 1200;        // encoder ticks per wheel revolution
  double pidRate_hz = 30;        // the board's PID loop rate ("m" is in ticks per PID step)
  double startupWait_s = 1.0;    // the board resets when the port opens
  double pollPeriod_s = 0.05;    // "e" polling
  double replyTimeout_s = 0.5;   // "b" unanswered → ask again
  double keepAlive_s = 0.4;      // a non-zero "m" is repeated (the board stops 2 s after the last)
  // The protocol has no checksum: on a line that corrupts bytes, replies that
  // still parse cannot be told from true ones. Every reply we can get is "OK",
  // two integers or (to "b") one; anything else is a garbled line. Two within
  // garbleWindow_s and no reply counts as a packet until garbleWindow_s after
  // the last garbled one: the link then holds zero and starts over, and stops
  // sending commands a corrupted byte could turn into motion. 0 = trust all.
  double garbleWindow_s = 1.0;
};

namespace line {
// Wheel speeds (left, right) in ticks per PID step for a body twist.
std::pair<int, int> wheelTicksPerStep(const Twist& t, const LineConfig& c);
std::string encodeMotor(const Twist& t, const LineConfig& c);  // "m L R\r"
// The longest reply line kept (issue 12): the board's longest is "-2147483648
// -2147483648"; a peer that never ends a line cannot make the buffer grow.
constexpr std::size_t kMaxLineBytes = 256;
// Splits a byte stream into lines (CR LF, LF or CR ended); a line longer than
// kMaxLineBytes is discarded whole (up to its end) and counted.
class LineReceiver {
 public:
  void feed(const std::uint8_t* p, std::size_t n, std::vector<std::string>& out);
  std::uint64_t droppedLines() const { return dropped_; }
  std::size_t bufferedBytes() const { return cur_.size(); }

 private:
  std::string cur_;
  bool overflow_ = false;
  std::uint64_t dropped_ = 0;
};
// "left right" encoder counts.
std::optional<std::pair<long long, long long>> parseEncoders(const std::string& line);
std::optional<long long> parseSingleInt(const std::string& line);

// Differential-drive dead reckoning from encoder counts.
class EncoderOdometry {
 public:
  void reset() { have_ = false; }
  // Returns the new odometry; a jump larger than `maxTicks` per update is taken
  // as a board reset and re-bases without moving.
  Odometry update(long long left, long long right, double t_s, const LineConfig& c);

 private:
  bool have_ = false;
  long long lastL_ = 0, lastR_ = 0;
  double lastT_ = 0;
  Odometry odom_;
};
}  // namespace line

class LineProtocolSession : public ProtocolSession {
 public:
  enum class Phase { Idle, Waiting, Checking, Ready, Closing };
  explicit LineProtocolSession(LineConfig cfg = {});
  std::string name() const override { return "line"; }
  void start(double now_s) override;
  void onBytes(const std::uint8_t* p, std::size_t n, double now_s) override;
  void tick(double now_s) override;
  void setCommand(const Twist& cmd, double now_s) override;
  void estop(double now_s) override;
  void beginClose(double now_s) override;
  void finishClose(double now_s) override;
  std::vector<Bytes> takeOutgoing() override;
  bool ready() const override { return phase_ == Phase::Ready; }
  double lastPacket_s() const override { return lastPacket_; }
  std::optional<Odometry> odometry() const override { return odom_; }
  void fillStatus(RobotStatus& s) const override;
  Phase phase() const { return phase_; }
  long long baudReported() const { return baud_; }
  std::uint64_t garbledLines() const { return garbled_; }

 private:
  void send(const std::string& s, double now_s);
  // A garbled reply line; whether replies are distrusted at now_s (see garbleWindow_s).
  void onGarbled(double now_s);
  bool distrusted(double now_s) const;
  LineConfig cfg_;
  Phase phase_ = Phase::Idle;
  line::LineReceiver rx_;
  line::EncoderOdometry integ_;
  std::optional<Odometry> odom_;
  std::vector<Bytes> out_;
  Twist cmd_;
  double phaseStart_ = 0, lastPoll_ = -1e9, lastMotor_ = -1e9, lastPacket_ = -1;
  long long baud_ = 0;
  std::uint64_t garbled_ = 0;
  double lastGarbled_ = -1e9, distrustUntil_ = -1e9;
};

}  // namespace sightline::robot
