// The simulator's ARCOS server applies SETA / SETV / SETRV / SETRA as the
// robot's velocity profile and answers CONFIG with its watchdog time and
// current limits: the server session byte for byte, then the real client
// against the networked simulator.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "sightline/robot/link_factory.hpp"
#include "sightline/sim/arcos_server.hpp"

using namespace sightline;
using namespace sightline::robot::arcos;
using namespace std::chrono_literals;

namespace {
void feed(sim::ArcosServerSession& s, const robot::Bytes& b, double t) { s.onBytes(b.data(), b.size(), t); }
void openSession(sim::ArcosServerSession& s, double t = 0) {
  for (std::uint8_t c : {SYNC0, SYNC1, SYNC2, OPEN}) feed(s, encodeCommand(c), t);
  s.takeOutgoing();
  ASSERT_TRUE(s.open());
}
std::vector<Packet> replies(sim::ArcosServerSession& s) {
  const auto b = s.takeOutgoing();
  std::vector<Packet> out;
  PacketReceiver r;
  r.feed(b.data(), b.size(), out);
  return out;
}
}  // namespace

TEST(ArcosServerLimits, seta_rampsForwardSpeed_negativeSetaIsDeceleration) {
  sim::ArcosServerSession s(sim::ArcosServerConfig{});
  openSession(s);
  feed(s, encodeInt(SETA, 200), 0);
  feed(s, encodeInt(SETA, -1000), 0);
  feed(s, encodeInt(VEL, 500), 0);
  s.profiledCommand(0);
  double t = 0;
  Twist c;
  for (int i = 1; i <= 100; ++i) {
    t = i * 0.01;
    feed(s, encodeCommand(PULSE), t);  // keep the watchdog fed
    c = s.profiledCommand(t);
  }
  EXPECT_NEAR(c.v_mps, 0.2, 1e-6);  // 200 mm/s² for 1 s, not the commanded 0.5
  feed(s, encodeInt(VEL, 0), t);
  for (int i = 0; i < 10; ++i) c = s.profiledCommand(t += 0.01);
  EXPECT_NEAR(c.v_mps, 0.1, 1e-6);  // 0.1 s at 1000 mm/s²
  for (int i = 0; i < 20; ++i) c = s.profiledCommand(t += 0.01);
  EXPECT_EQ(c.v_mps, 0.0);
}

TEST(ArcosServerLimits, withoutSeta_commandIsImmediate_andSetvSetrvClamp) {
  sim::ArcosServerSession s(sim::ArcosServerConfig{});
  openSession(s);
  feed(s, encodeInt(SETV, 300), 0);
  feed(s, encodeInt(SETRV, 30), 0);
  feed(s, encodeInt(VEL, 800), 0);
  feed(s, encodeInt(RVEL, -90), 0);
  s.profiledCommand(0);
  const Twist c = s.profiledCommand(0.01);
  EXPECT_NEAR(c.v_mps, 0.3, 1e-9);
  EXPECT_NEAR(c.w_radps, -30 * M_PI / 180, 1e-9);
}

TEST(ArcosServerLimits, setra_rampsTurnRate_estopIsImmediate) {
  sim::ArcosServerSession s(sim::ArcosServerConfig{});
  openSession(s);
  feed(s, encodeInt(SETRA, 45), 0);
  feed(s, encodeInt(RVEL, 90), 0);
  s.profiledCommand(0);
  Twist c;
  for (int i = 1; i <= 100; ++i) c = s.profiledCommand(i * 0.01);
  EXPECT_NEAR(c.w_radps, 45 * M_PI / 180, 1e-6);  // 1 s at 45 °/s²
  feed(s, encodeCommand(ESTOP), 1.0);
  c = s.profiledCommand(1.01);
  EXPECT_EQ(c.w_radps, 0.0);
  EXPECT_EQ(c.v_mps, 0.0);
}

TEST(ArcosServerLimits, newConnection_resetsLimits) {
  sim::ArcosServerSession s(sim::ArcosServerConfig{});
  openSession(s);
  feed(s, encodeInt(SETA, 100), 0);
  feed(s, encodeInt(SETV, 200), 0);
  feed(s, encodeCommand(CLOSE), 0);
  openSession(s);
  EXPECT_EQ(s.limits().accel_mps2, 0.0);
  EXPECT_DOUBLE_EQ(s.limits().maxV_mps, 2.2);
}

TEST(ArcosServerConfig, config1_answersWatchdogAndCurrentLimits) {
  sim::ArcosServerConfig cfg;
  cfg.watchdog_s = 1.5;
  sim::ArcosServerSession s(cfg);
  openSession(s);
  feed(s, encodeInt(SETV, 400), 0);
  feed(s, encodeInt(SETA, 250), 0);
  feed(s, encodeInt(CONFIG, 0), 0);
  EXPECT_TRUE(replies(s).empty());  // only argument 1 asks for the packet
  feed(s, encodeInt(CONFIG, 1), 0);
  const auto r = replies(s);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].type, kConfigPacket);
  const auto c = decodeConfig(r[0]);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->watchdog_ms, 1500);
  EXPECT_EQ(c->name, "sightline-sim");
  EXPECT_EQ(c->subtype, "p3dx-sh");
  EXPECT_EQ(c->transVelMax_mmps, 400);
  EXPECT_EQ(c->transAccel_mmps2, 250);
  EXPECT_EQ(c->sipCycle_ms, 100);
}

TEST(ArcosServerLimits, realClientOverLoopback_setaLimitsTheSimulatedRobot_watchdogReported) {
  std::string err;
  auto sc = sim::loadScenario("arena", err);
  ASSERT_TRUE(sc) << err;
  auto simulation = std::make_shared<sim::Simulation>(*sc, 3);
  sim::ArcosServerConfig cfg;
  cfg.port = 0;
  sim::ArcosSimServer server(simulation, cfg);
  ASSERT_TRUE(server.start(err)) << err;
  robot::ProtocolConfig pc;
  pc.arcos.maxAccel_mmps2 = 100;  // far below the scenario robot's own 1 m/s²
  auto link = robot::makeRobotLink(server.uri(), robot::Protocol::Arcos, pc, {}, err);
  ASSERT_TRUE(link) << err;
  ASSERT_TRUE(link->connect(err)) << err;
  const auto until = std::chrono::steady_clock::now() + 1s;
  while (std::chrono::steady_clock::now() < until) {
    link->sendVelocity({0.4, 0});
    std::this_thread::sleep_for(50ms);
  }
  const double v = simulation->odometry().twist.v_mps;
  // ~0.1 m/s after 1 s at 100 mm/s² (odometry noise and timing leave a margin);
  // without the profile it would be at 0.4 within 0.4 s.
  EXPECT_GT(v, 0.05);
  EXPECT_LT(v, 0.16);
  EXPECT_EQ(link->status().watchdog_ms, static_cast<int>(cfg.watchdog_s * 1000));
  link->sendVelocity({});
  link->disconnect();
  server.stop();
}

// Issue 10: the planner backs off after a bump, so the ARCOS link must report
// the bumper and the stall while the robot is pressed against a wall, and clear
// them once it has backed away.
TEST(ArcosServerBump, realClientOverLoopback_reportsBumpAndStall_whileInContact) {
  std::string err;
  auto sc = sim::loadScenario("wall-close", err);  // a low wall 9 cm ahead of the footprint
  ASSERT_TRUE(sc) << err;
  auto simulation = std::make_shared<sim::Simulation>(*sc, 3);
  sim::ArcosServerConfig cfg;
  cfg.port = 0;
  sim::ArcosSimServer server(simulation, cfg);
  ASSERT_TRUE(server.start(err)) << err;
  auto link = robot::makeRobotLink(server.uri(), robot::Protocol::Arcos, {}, {}, err);
  ASSERT_TRUE(link) << err;
  ASSERT_TRUE(link->connect(err)) << err;
  auto driveFor = [&](Twist cmd, std::chrono::milliseconds d) {
    const auto until = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < until) {
      link->sendVelocity(cmd);
      std::this_thread::sleep_for(50ms);
    }
  };
  EXPECT_FALSE(link->status().bumped);
  driveFor({0.2, 0}, 1500ms);  // reaches the wall after ~0.6 s and keeps pushing
  ASSERT_TRUE(simulation->inContact());
  RobotStatus st = link->status();
  EXPECT_TRUE(st.bumped);
  EXPECT_TRUE(st.bumpedFront);
  EXPECT_FALSE(st.bumpedRear);
  EXPECT_TRUE(st.stalled);
  driveFor({-0.2, 0}, 800ms);
  EXPECT_FALSE(simulation->inContact());
  st = link->status();
  EXPECT_FALSE(st.bumped);
  EXPECT_FALSE(st.stalled);
  link->sendVelocity({});
  link->disconnect();
  server.stop();
}
