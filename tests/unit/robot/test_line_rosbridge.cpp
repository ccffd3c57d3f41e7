#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "sightline/robot/line_protocol.hpp"
#include "sightline/robot/rosbridge.hpp"

using namespace sightline;
using namespace sightline::robot;

namespace {
std::vector<std::string> sentLines(ProtocolSession& s) {
  std::vector<std::string> out;
  for (const auto& b : s.takeOutgoing()) out.emplace_back(b.begin(), b.end());
  return out;
}
void feed(ProtocolSession& s, const std::string& text, double t) {
  s.onBytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), t);
}
}  // namespace

TEST(LineProtocol, motorCommand_convertsMetresPerSecondToTicksPerPidStep) {
  LineConfig c;
  c.wheelRadius_m = 0.05;
  c.trackWidth_m = 0.3;
  c.ticksPerRev = 1000;
  c.pidRate_hz = 30;
  // 0.2 m/s: 0.2 / (2π·0.05) rev/s · 1000 ticks / 30 steps = 21.22 → 21.
  EXPECT_EQ(line::encodeMotor({0.2, 0}, c), "m 21 21\r");
  // Pure turn at 1 rad/s: wheels at ∓0.15 m/s → ∓15.92 → ∓16; left first.
  EXPECT_EQ(line::encodeMotor({0, 1.0}, c), "m -16 16\r");
}

TEST(LineProtocol, encoderReply_parsesLeftThenRight) {
  EXPECT_EQ(line::parseEncoders("120 -45"), std::make_pair(120LL, -45LL));
  EXPECT_FALSE(line::parseEncoders("OK"));
  EXPECT_FALSE(line::parseEncoders("12 x"));
  EXPECT_FALSE(line::parseEncoders("1 2 3"));
}

TEST(LineProtocol, receiver_splitsCrLfLinesAcrossChunks) {
  line::LineReceiver r;
  std::vector<std::string> out;
  const std::string a = "OK\r\n12 3", b = "4\r\nInvalid Command\r\n";
  r.feed(reinterpret_cast<const std::uint8_t*>(a.data()), a.size(), out);
  r.feed(reinterpret_cast<const std::uint8_t*>(b.data()), b.size(), out);
  EXPECT_EQ(out, (std::vector<std::string>{"OK", "12 34", "Invalid Command"}));
}

TEST(LineProtocol, startup_waitsThenChecksBaudThenResetsAndPolls) {
  LineConfig c;
  c.startupWait_s = 1.0;
  LineProtocolSession s(c);
  s.start(0);
  s.tick(0.5);
  EXPECT_TRUE(sentLines(s).empty());  // the board is still resetting
  s.tick(1.0);
  EXPECT_EQ(sentLines(s), (std::vector<std::string>{"b\r"}));
  EXPECT_FALSE(s.ready());
  feed(s, "57600\r\n", 1.05);
  EXPECT_TRUE(s.ready());
  EXPECT_EQ(s.baudReported(), 57600);
  s.tick(1.1);
  EXPECT_EQ(sentLines(s), (std::vector<std::string>{"r\r", "e\r"}));
}

TEST(LineProtocol, encoderCounts_becomeOdometry) {
  LineConfig c;
  c.startupWait_s = 0;
  c.wheelRadius_m = 0.05;
  c.ticksPerRev = 1000;
  c.trackWidth_m = 0.3;
  LineProtocolSession s(c);
  s.start(0);
  s.tick(0);
  feed(s, "57600\r\n", 0);
  feed(s, "0 0\r\n", 0.1);
  // One revolution of each wheel: 2π·0.05 m straight ahead in 1 s.
  feed(s, "1000 1000\r\n", 1.1);
  ASSERT_TRUE(s.odometry());
  EXPECT_NEAR(s.odometry()->pose.x_m, 2 * M_PI * 0.05, 1e-9);
  EXPECT_NEAR(s.odometry()->pose.y_m, 0, 1e-9);
  EXPECT_NEAR(s.odometry()->twist.v_mps, 2 * M_PI * 0.05, 1e-9);
  // Right wheel only: turns left (CCW positive).
  feed(s, "1000 1100\r\n", 1.2);
  EXPECT_GT(s.odometry()->pose.theta_rad, 0);
}

TEST(LineProtocol, stopAndClose_sendM00) {
  LineConfig c;
  c.startupWait_s = 0;
  LineProtocolSession s(c);
  s.start(0);
  s.tick(0);
  feed(s, "57600\r\n", 0);
  sentLines(s);
  s.setCommand({0.1, 0}, 0.1);
  EXPECT_EQ(sentLines(s).size(), 1u);
  s.beginClose(0.2);
  EXPECT_EQ(sentLines(s), (std::vector<std::string>{"m 0 0\r"}));
}

TEST(Rosbridge, start_advertisesThenSubscribes_withTypeNameSpelling) {
  for (bool ros2 : {false, true}) {
    RosbridgeConfig c;
    c.ros2TypeNames = ros2;
    RosbridgeSession s(c);
    s.start(0);
    const auto m = sentLines(s);
    ASSERT_EQ(m.size(), 2u);
    const auto a = nlohmann::json::parse(m[0]), b = nlohmann::json::parse(m[1]);
    EXPECT_EQ(a["op"], "advertise");
    EXPECT_EQ(a["topic"], "/cmd_vel");
    EXPECT_EQ(a["type"], ros2 ? "geometry_msgs/msg/Twist" : "geometry_msgs/Twist");
    EXPECT_EQ(b["op"], "subscribe");
    EXPECT_EQ(b["topic"], "/odom");
    EXPECT_EQ(b["type"], ros2 ? "nav_msgs/msg/Odometry" : "nav_msgs/Odometry");
  }
}

TEST(Rosbridge, publishTwist_hasLinearXAngularZ) {
  const auto j = nlohmann::json::parse(rosbridge::publishTwist("/cmd_vel", {0.25, -0.5}));
  EXPECT_EQ(j["op"], "publish");
  EXPECT_DOUBLE_EQ(j["msg"]["linear"]["x"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(j["msg"]["angular"]["z"].get<double>(), -0.5);
  EXPECT_DOUBLE_EQ(j["msg"]["linear"]["y"].get<double>(), 0.0);
}

namespace {
std::string odomJson(bool ros2, const std::string& topic = "/odom") {
  nlohmann::json stamp = ros2 ? nlohmann::json{{"sec", 10}, {"nanosec", 500000000}}
                              : nlohmann::json{{"secs", 10}, {"nsecs", 500000000}};
  nlohmann::json header = {{"stamp", stamp}, {"frame_id", "odom"}};
  if (!ros2) header["seq"] = 3;
  const double yaw = 0.5;
  nlohmann::json msg = {
      {"header", header},
      {"child_frame_id", "base_link"},
      {"pose",
       {{"pose",
         {{"position", {{"x", 1.5}, {"y", -2.0}, {"z", 0}}},
          {"orientation", {{"x", 0}, {"y", 0}, {"z", std::sin(yaw / 2)}, {"w", std::cos(yaw / 2)}}}}},
        {"covariance", std::vector<double>(36, 0.0)}}},
      {"twist",
       {{"twist", {{"linear", {{"x", 0.3}, {"y", 0}, {"z", 0}}}, {"angular", {{"x", 0}, {"y", 0}, {"z", 0.1}}}}},
        {"covariance", std::vector<double>(36, 0.0)}}}};
  return nlohmann::json{{"op", "publish"}, {"topic", topic}, {"msg", msg}}.dump();
}
}  // namespace

TEST(Rosbridge, odometry_parsesRos1AndRos2Headers) {
  for (bool ros2 : {false, true}) {
    const auto m = rosbridge::parseOdometry(odomJson(ros2), "/odom");
    ASSERT_TRUE(m) << ros2;
    EXPECT_DOUBLE_EQ(m->pose.x_m, 1.5);
    EXPECT_DOUBLE_EQ(m->pose.y_m, -2.0);
    EXPECT_NEAR(m->pose.theta_rad, 0.5, 1e-12);
    EXPECT_DOUBLE_EQ(m->twist.v_mps, 0.3);
    EXPECT_DOUBLE_EQ(m->twist.w_radps, 0.1);
    EXPECT_DOUBLE_EQ(m->stamp_s, 10.5);
    EXPECT_EQ(m->childFrameId, "base_link");
  }
}

TEST(Rosbridge, odometry_escapedSlashesAndOtherTopicsAndNulls) {
  std::string escaped = odomJson(false);
  const auto pos = escaped.find("\"/odom\"");
  escaped.replace(pos, 7, "\"\\/odom\"");  // rosbridge escapes '/' as '\/'
  EXPECT_TRUE(rosbridge::parseOdometry(escaped, "/odom"));
  EXPECT_FALSE(rosbridge::parseOdometry(odomJson(false, "/other"), "/odom"));
  std::string withNull = odomJson(false);
  withNull.replace(withNull.find("1.5"), 3, "null");  // NaN arrives as null
  EXPECT_FALSE(rosbridge::parseOdometry(withNull, "/odom"));
  EXPECT_FALSE(rosbridge::parseOdometry("{\"op\":\"publish\"", "/odom"));
  EXPECT_FALSE(rosbridge::parseOdometry("42", "/odom"));
}

namespace {
std::string odomWithOrientation(double qx, double qy, double qz, double qw) {
  const nlohmann::json msg = {
      {"pose",
       {{"pose",
         {{"position", {{"x", 0}, {"y", 0}}}, {"orientation", {{"x", qx}, {"y", qy}, {"z", qz}, {"w", qw}}}}}}}};
  return nlohmann::json{{"op", "publish"}, {"topic", "/odom"}, {"msg", msg}}.dump();
}
}  // namespace

// Seen writing fuzz_rosbridge's finiteness check: finite but huge components
// overflowed 1 - 2(y² + z²) to inf - inf = NaN, and a NaN yaw was taken as
// odometry. The yaw of a quaternion does not depend on its scale (nor does it
// now for one that is not unit).
TEST(Rosbridge, odometry_yawIsFiniteAndScaleFree_forHugeTinyOrUnnormalisedQuaternions) {
  const double yaw = 0.5, z = std::sin(yaw / 2), w = std::cos(yaw / 2);
  for (double scale : {1.0, 2.0, 1e200, 1e-200, 1e308}) {
    const auto m = rosbridge::parseOdometry(odomWithOrientation(0, 0, z * scale, w * scale), "/odom");
    ASSERT_TRUE(m) << scale;
    EXPECT_NEAR(m->pose.theta_rad, yaw, 1e-12) << scale;
  }
  const auto huge = rosbridge::parseOdometry(odomWithOrientation(1e200, -1e200, 1e200, 1e200), "/odom");
  ASSERT_TRUE(huge);
  EXPECT_TRUE(std::isfinite(huge->pose.theta_rad));
  const auto zero = rosbridge::parseOdometry(odomWithOrientation(0, 0, 0, 0), "/odom");
  ASSERT_TRUE(zero);  // some drivers send the zero quaternion for "no orientation"
  EXPECT_EQ(zero->pose.theta_rad, 0.0);
}

TEST(Rosbridge, session_readyOnlyAfterOdometry_andRepublishesWhileMoving) {
  RosbridgeSession s;
  s.start(0);
  sentLines(s);
  EXPECT_FALSE(s.ready());
  feed(s, odomJson(true), 0.1);
  EXPECT_TRUE(s.ready());
  ASSERT_TRUE(s.odometry());
  EXPECT_DOUBLE_EQ(s.odometry()->t_s, 0.1);  // our clock, not the robot's stamp
  s.setCommand({0.2, 0}, 0.2);
  EXPECT_EQ(sentLines(s).size(), 1u);
  s.tick(0.3);
  EXPECT_TRUE(sentLines(s).empty());
  s.tick(0.45);
  EXPECT_EQ(sentLines(s).size(), 1u);
  s.beginClose(0.5);
  const auto m = sentLines(s);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(m[0])["msg"]["linear"]["x"].get<double>(), 0.0);
  EXPECT_EQ(nlohmann::json::parse(m[1])["op"], "unadvertise");
}

namespace {
// A session in Ready at t = 0 (no start-up wait), its outgoing queue emptied.
void makeReady(LineProtocolSession& s) {
  s.start(0);
  s.tick(0);
  feed(s, "57600\r\n", 0);
  sentLines(s);
}
}  // namespace

TEST(LineProtocol, garbledReplies_twiceWithinTheWindow_areDistrusted_untilTheLineIsClean) {
  // The protocol has no checksum: on a line that corrupts bytes, a corrupted
  // reply that still reads as "OK" would keep the link trusting the board.
  // Two garbled lines within a second and nothing counts as a packet, nothing
  // but a stop is sent, until a second has passed without one.
  LineConfig c;
  c.startupWait_s = 0;
  LineProtocolSession s(c);
  makeReady(s);
  s.setCommand({0.2, 0}, 0.05);
  ASSERT_EQ(sentLines(s).size(), 1u);  // driving
  feed(s, "OK\r\n", 0.10);
  EXPECT_DOUBLE_EQ(s.lastPacket_s(), 0.10);
  feed(s, "O+\r\n", 0.20);  // one garbled line: tolerated (noise once)
  feed(s, "OK\r\n", 0.25);
  EXPECT_DOUBLE_EQ(s.lastPacket_s(), 0.25);
  feed(s, "1 2 x\r\n", 0.30);  // the second within 1 s: distrusted until 1.30, the board stopped at once
  EXPECT_EQ(sentLines(s), (std::vector<std::string>{"m 0 0\r"}));
  feed(s, "OK\r\n10 10\r\n", 0.35);
  EXPECT_DOUBLE_EQ(s.lastPacket_s(), 0.25);
  EXPECT_FALSE(s.odometry());  // a reading that parses is not trusted either
  EXPECT_EQ(s.garbledLines(), 2u);
  s.tick(0.40);
  EXPECT_TRUE(sentLines(s).empty());  // no polling: an "e" corrupted to "m" would move the board
  s.setCommand({0.3, 0}, 0.45);
  EXPECT_TRUE(sentLines(s).empty());  // motion waits
  s.setCommand({0, 0}, 0.50);
  EXPECT_EQ(sentLines(s), (std::vector<std::string>{"m 0 0\r"}));  // a stop is still sent
  s.setCommand({0.2, 0}, 0.55);
  EXPECT_TRUE(sentLines(s).empty());
  feed(s, "OK\r\n", 1.35);  // a second after the last garbled line: trusted again
  EXPECT_DOUBLE_EQ(s.lastPacket_s(), 1.35);
  s.tick(1.40);  // polling, and the held command again
  EXPECT_EQ(sentLines(s), (std::vector<std::string>{"e\r", line::encodeMotor({0.2, 0}, c)}));
}

TEST(LineProtocol, garbleWindowZero_trustsEveryReplyThatParses) {
  LineConfig c;
  c.startupWait_s = 0;
  c.garbleWindow_s = 0;
  LineProtocolSession s(c);
  makeReady(s);
  feed(s, "O+\r\nInvalid Command\r\nOK\r\n", 0.2);
  EXPECT_DOUBLE_EQ(s.lastPacket_s(), 0.2);
  EXPECT_EQ(s.garbledLines(), 2u);
}
