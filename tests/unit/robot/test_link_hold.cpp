// Link health (issue 12): a robot that goes quiet is told to stop after the
// hold timeout (0.3 s) without the link being torn down, so a connection that
// only hiccups is not restarted, and a silent fault still stops the robot
// within 0.5 s of its last report. A fake transport and session stand in for
// the wire: the session reports packets while `alive` is set and records what
// it was last told to do.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "sightline/robot/stream_link.hpp"

using namespace sightline;
using namespace sightline::robot;
using namespace std::chrono_literals;

namespace {
class NullTransport : public Transport {
 public:
  bool open(std::string&) override {
    open_ = true;
    return true;
  }
  void close() override { open_ = false; }
  bool write(const std::uint8_t*, std::size_t) override { return open_; }
  TransportState state() const override { return open_ ? TransportState::Open : TransportState::Closed; }
  std::string lastError() const override { return {}; }
  std::string describe() const override { return "null://"; }

 private:
  std::atomic<bool> open_{false};
};

struct Shared {
  std::atomic<bool> alive{true};
  std::mutex m;
  Twist cmd;
  int starts = 0;
};

class FakeSession : public ProtocolSession {
 public:
  explicit FakeSession(Shared& s) : s_(s) {}
  std::string name() const override { return "fake"; }
  void start(double now) override {
    std::lock_guard lk(s_.m);
    ++s_.starts;
    s_.cmd = {};
    last_ = now;
  }
  void onBytes(const std::uint8_t*, std::size_t, double) override {}
  void tick(double now) override {
    if (s_.alive) last_ = now;  // the robot reports every tick while alive
  }
  void setCommand(const Twist& c, double) override {
    std::lock_guard lk(s_.m);
    s_.cmd = c;
  }
  void estop(double now) override { setCommand({}, now); }
  void beginClose(double) override {}
  void finishClose(double) override {}
  std::vector<Bytes> takeOutgoing() override { return {}; }
  bool ready() const override { return true; }
  double lastPacket_s() const override { return last_; }
  std::optional<Odometry> odometry() const override { return std::nullopt; }
  void fillStatus(RobotStatus&) const override {}

 private:
  Shared& s_;
  double last_ = -1;
};

Twist commanded(Shared& s) {
  std::lock_guard lk(s.m);
  return s.cmd;
}
}  // namespace

TEST(LinkHold, quietRobot_isHeldAtZeroBeforeTheLinkIsLost_andDrivenAgainWithoutAReconnection) {
  Shared shared;
  LinkOptions o;
  o.lostTimeout_s = 3.0;  // far beyond the hold, so only the hold can stop it here
  StreamRobotLink link(std::make_unique<NullTransport>(), std::make_unique<FakeSession>(shared), o);
  std::string err;
  ASSERT_TRUE(link.connect(err)) << err;
  link.sendVelocity({0.3, 0.1});
  EXPECT_DOUBLE_EQ(commanded(shared).v_mps, 0.3);

  shared.alive = false;  // the robot goes quiet with the command still on
  std::this_thread::sleep_for(std::chrono::duration<double>(o.holdTimeout_s + 0.2));
  EXPECT_DOUBLE_EQ(commanded(shared).v_mps, 0.0) << "still driving a robot that stopped reporting";
  EXPECT_DOUBLE_EQ(commanded(shared).w_radps, 0.0);
  link.sendVelocity({0.3, 0.1});  // the operator keeps the stick forward: still held
  EXPECT_DOUBLE_EQ(commanded(shared).v_mps, 0.0);
  const RobotStatus quiet = link.status();
  EXPECT_EQ(quiet.state, LinkState::Connected) << "a hold is not a loss";
  EXPECT_GT(quiet.lastPacketAge_s, o.holdTimeout_s);

  shared.alive = true;  // it reports again: the next command drives it
  std::this_thread::sleep_for(100ms);
  link.sendVelocity({0.3, 0.1});
  EXPECT_DOUBLE_EQ(commanded(shared).v_mps, 0.3);
  const RobotStatus back = link.status();
  EXPECT_EQ(back.connectEpoch, quiet.connectEpoch) << "the connection was restarted";
  EXPECT_EQ(back.reconnects, 0);
  link.disconnect();
}

TEST(LinkHold, holdLongerThanTheLostTimeout_theLostTimeoutStillStops) {
  Shared shared;
  LinkOptions o;
  o.holdTimeout_s = 5.0;
  o.lostTimeout_s = 0.3;
  o.autoReconnect = false;
  StreamRobotLink link(std::make_unique<NullTransport>(), std::make_unique<FakeSession>(shared), o);
  std::string err;
  ASSERT_TRUE(link.connect(err)) << err;
  link.sendVelocity({0.2, 0.0});
  shared.alive = false;
  std::this_thread::sleep_for(600ms);
  EXPECT_DOUBLE_EQ(commanded(shared).v_mps, 0.0);
  EXPECT_NE(link.status().state, LinkState::Connected);
  link.disconnect();
}
