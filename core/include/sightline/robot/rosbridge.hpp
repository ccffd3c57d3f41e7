#pragma once
// rosbridge v2 JSON (shared/PROTOCOLS.md §2): advertise and publish
// geometry_msgs/Twist, subscribe to nav_msgs/Odometry. One JSON object per
// WebSocket text message.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "sightline/robot/protocol_session.hpp"

namespace sightline::robot {

struct RosbridgeConfig {
  std::string cmdTopic = "/cmd_vel";
  std::string odomTopic = "/odom";
  bool ros2TypeNames = false;   // "geometry_msgs/msg/Twist" instead of "geometry_msgs/Twist"
  double keepAlive_s = 0.2;     // a non-zero Twist is republished this often
};

namespace rosbridge {
// Limits against a hostile or broken peer (issue 12), checked before a message
// is turned into a JSON tree: an Odometry message is ~2 kB and 6 levels deep.
constexpr std::size_t kMaxMessageBytes = 256 * 1024;
constexpr int kMaxJsonDepth = 32;

std::string advertise(const std::string& topic, const std::string& type);
std::string subscribe(const std::string& topic, const std::string& type);
std::string publishTwist(const std::string& topic, const Twist& t);
std::string unadvertise(const std::string& topic);

struct OdomMessage {
  Pose2D pose;
  Twist twist;
  double stamp_s = 0;  // header stamp (ROS 1 secs/nsecs or ROS 2 sec/nanosec), 0 if absent
  std::string frameId, childFrameId;
};
// A publish on `topic` carrying nav_msgs/Odometry; nullopt for anything else
// (other ops, other topics, malformed JSON, missing or null fields).
// `why`, when given, says why a message was refused by a limit or was not JSON
// (left empty for valid JSON that is simply not our odometry).
std::optional<OdomMessage> parseOdometry(const std::string& text, const std::string& topic,
                                         std::string* why = nullptr);
}  // namespace rosbridge

class RosbridgeSession : public ProtocolSession {
 public:
  explicit RosbridgeSession(RosbridgeConfig cfg = {});
  std::string name() const override { return "rosbridge"; }
  void start(double now_s) override;
  void onBytes(const std::uint8_t* p, std::size_t n, double now_s) override;
  void tick(double now_s) override;
  void setCommand(const Twist& cmd, double now_s) override;
  void estop(double now_s) override;
  void beginClose(double now_s) override;
  void finishClose(double now_s) override;
  std::vector<Bytes> takeOutgoing() override;
  // rosbridge never answers, so "ready" means odometry has arrived.
  bool ready() const override { return started_ && lastPacket_ >= 0; }
  double lastPacket_s() const override { return lastPacket_; }
  std::optional<Odometry> odometry() const override { return odom_; }
  void fillStatus(RobotStatus& s) const override;
  // Messages discarded as malformed or over a limit, and the last reason.
  std::uint64_t rejectedMessages() const { return rejected_; }
  const std::string& lastRejection() const { return lastRejection_; }

 private:
  void send(const std::string& s);
  RosbridgeConfig cfg_;
  bool started_ = false;
  std::optional<Odometry> odom_;
  std::vector<Bytes> out_;
  Twist cmd_;
  bool commanded_ = false;
  double lastPacket_ = -1, lastPublish_ = -1e9;
  std::string frameId_;
  std::uint64_t rejected_ = 0;
  std::string lastRejection_;
};

}  // namespace sightline::robot
