#include <gtest/gtest.h>

#include "arcos_peer.hpp"
#include "sightline/robot/arcos_client.hpp"

using namespace sightline;
using namespace sightline::robot;
using namespace sightline::robot::arcos;
using sightline::test::reply;
using sightline::test::sent;
using sightline::test::sip;

namespace {
void syncUp(ArcosClientSession& s, double t = 0) {
  s.start(t);
  sent(s);
  reply(s, SYNC0, t);
  reply(s, SYNC1, t);
  reply(s, makeSync2Reply({"sightline-sim", "Pioneer", "p3dx-sh"}), t);
  sent(s);
  reply(s, sip(), t);
}
}  // namespace

TEST(ArcosClient, syncSequence_thenOpenEnableAndReady) {
  ArcosClientSession s;
  s.start(0);
  auto p = sent(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].type, SYNC0);
  reply(s, SYNC0, 0.01);
  p = sent(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].type, SYNC1);
  reply(s, SYNC1, 0.02);
  p = sent(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].type, SYNC2);
  reply(s, makeSync2Reply({"MobileSim", "Pioneer", "p3dx"}), 0.03);
  p = sent(s);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].type, OPEN);
  EXPECT_EQ(p[1].type, ENABLE);
  EXPECT_EQ(decodeIntArg(p[1]), 1);
  EXPECT_EQ(p[2].type, CONFIG);  // config packet requested after OPEN (PROTOCOLS.md §1 step 3)
  EXPECT_EQ(decodeIntArg(p[2]), 1);
  EXPECT_FALSE(s.ready());
  reply(s, sip(), 0.1);
  EXPECT_TRUE(s.ready());
  EXPECT_EQ(s.robotInfo().name, "MobileSim");
  EXPECT_EQ(s.robotInfo().subclass, "p3dx");
  RobotStatus st;
  s.fillStatus(st);
  EXPECT_EQ(st.robotName, "MobileSim");
  EXPECT_DOUBLE_EQ(st.battery_v, 13.0);
  EXPECT_TRUE(st.motorsEnabled);
}

TEST(ArcosClient, outOfOrderReply_restartsAtSync0) {
  ArcosClientSession s;
  s.start(0);
  sent(s);
  reply(s, SYNC0, 0);
  sent(s);
  reply(s, SYNC2, 0);  // expected SYNC1
  const auto p = sent(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].type, SYNC0);
  EXPECT_EQ(s.phase(), ArcosClientSession::Phase::Sync0);
  EXPECT_EQ(s.syncRestarts(), 1);
}

TEST(ArcosClient, statusPacketDuringSync_sendsCloseAndRestarts) {
  ArcosClientSession s;
  s.start(0);
  sent(s);
  reply(s, sip(), 0.05);  // robot still open from an earlier client
  const auto p = sent(s);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].type, CLOSE);
  EXPECT_EQ(p[1].type, SYNC0);
  EXPECT_FALSE(s.ready());
}

TEST(ArcosClient, noSyncReply_retriesAfterTimeout) {
  ArcosClientSession s;
  s.start(0);
  sent(s);
  s.tick(0.3);
  EXPECT_TRUE(sent(s).empty());
  s.tick(0.6);
  const auto p = sent(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].type, SYNC0);
}

TEST(ArcosClient, setCommand_sendsVelAndRvelInMmAndDegrees) {
  ArcosClientSession s;
  syncUp(s);
  s.setCommand({0.2, -15.0 * M_PI / 180.0}, 1.0);
  const auto p = sent(s);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].type, VEL);
  EXPECT_EQ(decodeIntArg(p[0]), 200);
  EXPECT_EQ(p[1].type, RVEL);
  EXPECT_EQ(decodeIntArg(p[1]), -15);
  s.setCommand({0.2, -15.0 * M_PI / 180.0}, 1.01);  // unchanged → nothing new
  EXPECT_TRUE(sent(s).empty());
}

TEST(ArcosClient, keepAlive_somethingSentEvery400msWhileIdle) {
  ArcosClientSession s;
  syncUp(s, 0);
  for (double t = 0.02; t < 5.0; t += 0.02) {
    s.tick(t);
    const auto p = sent(s);
    if (!p.empty()) {
      EXPECT_EQ(p[0].type, PULSE);
    }
  }
  // Check the gap bound directly: 2 s of ticks produce at least 4 pulses.
  int n = 0;
  for (double t = 5.0; t < 7.0; t += 0.02) {
    s.tick(t);
    n += static_cast<int>(sent(s).size());
  }
  EXPECT_GE(n, 4);
}

TEST(ArcosClient, keepAlive_repeatsMotionWhileMoving) {
  ArcosClientSession s;
  syncUp(s, 0);
  s.setCommand({0.3, 0}, 0.0);
  sent(s);
  s.tick(0.5);
  const auto p = sent(s);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].type, VEL);
  EXPECT_EQ(decodeIntArg(p[0]), 300);
}

TEST(ArcosClient, vel2Mode_sendsWheelSpeedsInDivisorUnits) {
  ArcosClientConfig c;
  c.useVel2 = true;
  ArcosClientSession s(c);
  syncUp(s);
  s.setCommand({0.4, 0}, 1.0);
  const auto p = sent(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].type, VEL2);
  EXPECT_EQ(decodeVel2Arg(p[0]), std::make_pair(20, 20));  // 400 mm/s / 20
}

TEST(ArcosClient, limitsAreSentAfterSync) {
  ArcosClientConfig c;
  c.maxAccel_mmps2 = 1000;
  c.maxVel_mmps = 600;
  c.maxRotVel_degps = 90;
  ArcosClientSession s(c);
  s.start(0);
  sent(s);
  reply(s, SYNC0, 0);
  reply(s, SYNC1, 0);
  sent(s);
  reply(s, makeSync2Reply({"r", "Pioneer", "p3dx-sh"}), 0);
  const auto p = sent(s);
  std::vector<int> types;
  for (const auto& k : p) types.push_back(k.type);
  EXPECT_EQ(types, (std::vector<int>{OPEN, ENABLE, SETA, SETA, SETV, SETRV, CONFIG}));
  EXPECT_EQ(decodeIntArg(p[2]), 1000);
  EXPECT_EQ(decodeIntArg(p[3]), -1000);
}

TEST(ArcosClient, estopAndCleanClose) {
  ArcosClientSession s;
  syncUp(s);
  s.estop(1.0);
  auto p = sent(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].type, ESTOP);
  s.beginClose(1.1);
  p = sent(s);
  ASSERT_GE(p.size(), 1u);
  EXPECT_EQ(p.back().type, ENABLE);
  EXPECT_EQ(decodeIntArg(p.back()), 0);
  s.finishClose(1.2);
  p = sent(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].type, CLOSE);
}

TEST(ArcosClient, restart_forgetsCommand) {
  ArcosClientSession s;
  syncUp(s);
  s.setCommand({0.3, 0}, 1.0);
  syncUp(s, 2.0);  // a new connection
  s.tick(2.5);
  const auto p = sent(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].type, PULSE);  // not the old VEL 300
}

TEST(ArcosClient, odometryFromSip_usesSubclassFactors) {
  ArcosClientSession s;
  s.start(0);
  reply(s, SYNC0, 0);
  reply(s, SYNC1, 0);
  reply(s, makeSync2Reply({"MobileSim", "Pioneer", "p3dx"}), 0);
  reply(s, sip(0), 0.1);
  reply(s, sip(1000), 0.2);
  ASSERT_TRUE(s.odometry());
  EXPECT_NEAR(s.odometry()->pose.x_m, 0.485, 1e-9);
  EXPECT_DOUBLE_EQ(s.odometry()->t_s, 0.2);
}
