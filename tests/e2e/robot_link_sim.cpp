// The real ARCOS client against the simulator's ARCOS server over loopback,
// in process: what the GUI's default run does.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "sightline/robot/link_factory.hpp"
#include "sightline/robot/tcp_transport.hpp"
#include "sightline/sim/arcos_server.hpp"
#include "sightline/sim/direct_link.hpp"

using namespace sightline;
using namespace std::chrono_literals;

namespace {
std::shared_ptr<sim::Simulation> makeSim() {
  std::string err;
  auto sc = sim::loadScenario("arena", err);
  EXPECT_TRUE(sc) << err;
  return std::make_shared<sim::Simulation>(*sc, 7);
}
std::unique_ptr<robot::StreamRobotLink> arcosLink(const std::string& uri, robot::LinkOptions o = {}) {
  std::string err;
  auto l = robot::makeRobotLink(uri, robot::Protocol::Arcos, {}, o, err);
  EXPECT_TRUE(l) << err;
  return l;
}
template <class F>
bool waitFor(F f, double s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
  while (std::chrono::steady_clock::now() < until) {
    if (f()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return f();
}
}  // namespace

TEST(RobotLinkSim, arcosClientOverLoopback_syncsDrivesAndStops) {
  auto simulation = makeSim();
  sim::ArcosServerConfig cfg;
  cfg.port = 0;
  sim::ArcosSimServer server(simulation, cfg);
  std::string err;
  ASSERT_TRUE(server.start(err)) << err;
  ASSERT_NE(server.port(), 0);
  auto link = arcosLink(server.uri());
  ASSERT_TRUE(link->connect(err)) << err;
  auto st = link->status();
  EXPECT_EQ(st.robotName, "sightline-sim");
  EXPECT_EQ(st.robotSubclass, "p3dx-sh");
  EXPECT_EQ(st.connectEpoch, 1u);
  const Pose2D p0 = simulation->truePose();
  for (int i = 0; i < 20; ++i) {  // 1 s at 0.2 m/s
    link->sendVelocity({0.2, 0});
    std::this_thread::sleep_for(50ms);
  }
  link->sendVelocity({});
  EXPECT_TRUE(waitFor([&] { return std::abs(simulation->odometry().twist.v_mps) < 1e-3; }, 1.0));
  const double moved = std::hypot(simulation->truePose().x_m - p0.x_m, simulation->truePose().y_m - p0.y_m);
  EXPECT_NEAR(moved, 0.2, 0.05);
  EXPECT_TRUE(waitFor([&] { return std::abs(link->latestOdometry()->pose.x_m - moved) < 0.03; }, 0.5));
  link->disconnect();
  EXPECT_TRUE(waitFor([&] { return !server.clientConnected(); }, 1.0));
  server.stop();
}

TEST(RobotLinkSim, serverGoesAway_linkLost_zeroVelocity_thenReconnectsWithNewEpoch) {
  auto simulation = makeSim();
  sim::ArcosServerConfig cfg;
  cfg.port = 0;
  auto server = std::make_unique<sim::ArcosSimServer>(simulation, cfg);
  std::string err;
  ASSERT_TRUE(server->start(err)) << err;
  const auto port = server->port();
  robot::LinkOptions o;
  o.reconnectMax_s = 0.3;
  auto link = arcosLink(server->uri(), o);
  ASSERT_TRUE(link->connect(err)) << err;
  link->sendVelocity({0.3, 0});
  EXPECT_TRUE(waitFor([&] { return link->latestOdometry()->twist.v_mps > 0.2; }, 1.5));
  server->stop();
  EXPECT_TRUE(waitFor([&] { return link->status().state == LinkState::Lost; }, 1.5));
  EXPECT_FALSE(link->status().error.empty());
  EXPECT_TRUE(waitFor([&] { return link->latestOdometry()->twist.v_mps == 0.0; }, 1.0));  // not believed moving
  EXPECT_TRUE(link->status().odometryStale);
  // The robot comes back on the same port: the link reconnects by itself.
  cfg.port = port;
  server = std::make_unique<sim::ArcosSimServer>(simulation, cfg);
  ASSERT_TRUE(server->start(err)) << err;
  EXPECT_TRUE(waitFor([&] { return link->status().state == LinkState::Connected; }, 5.0));
  const auto st = link->status();
  EXPECT_EQ(st.connectEpoch, 2u);
  EXPECT_EQ(st.reconnects, 1);
  // Nothing moves until commanded again.
  std::this_thread::sleep_for(500ms);
  EXPECT_LT(std::abs(simulation->odometry().twist.v_mps), 1e-3);
  link->disconnect();
  server->stop();
}

TEST(RobotLinkSim, silentClient_watchdogStopsRobot) {
  auto simulation = makeSim();
  sim::ArcosServerConfig cfg;
  cfg.port = 0;
  cfg.watchdog_s = 0.3;
  sim::ArcosSimServer server(simulation, cfg);
  std::string err;
  ASSERT_TRUE(server.start(err)) << err;
  // A raw client that syncs, opens, sends VEL once, then says nothing more.
  robot::TcpTransport t("127.0.0.1", server.port());
  ASSERT_TRUE(t.open(err)) << err;
  using namespace robot::arcos;
  for (auto c : {SYNC0, SYNC1, SYNC2}) {
    t.write(encodeCommand(c));
    std::this_thread::sleep_for(20ms);
  }
  t.write(encodeCommand(OPEN));
  t.write(encodeInt(VEL, 300));
  EXPECT_TRUE(waitFor([&] { return simulation->odometry().twist.v_mps > 0.1; }, 1.0));
  EXPECT_TRUE(waitFor([&] { return std::abs(simulation->odometry().twist.v_mps) < 1e-3; }, 1.5));
  EXPECT_GE(server.watchdogStops(), 1);
  t.close();
  server.stop();
}

TEST(RobotLinkSim, directLink_commandsAndReadsTheSimulation) {
  auto simulation = makeSim();
  sim::DirectSimLink link(simulation);
  link.sendVelocity({0.3, 0});  // ignored before connect
  simulation->step(0.1);
  EXPECT_EQ(simulation->odometry().twist.v_mps, 0.0);
  std::string err;
  ASSERT_TRUE(link.connect(err));
  link.sendVelocity({0.3, 0});
  for (int i = 0; i < 50; ++i) simulation->step(0.02);
  ASSERT_TRUE(link.latestOdometry());
  EXPECT_GT(link.latestOdometry()->twist.v_mps, 0.2);
  link.disconnect();
  for (int i = 0; i < 50; ++i) simulation->step(0.02);
  EXPECT_LT(std::abs(simulation->odometry().twist.v_mps), 1e-3);
}
