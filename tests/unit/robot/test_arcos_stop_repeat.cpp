// A stop is sent again (issue 12, link faults on datagrams): over UDP a lost
// VEL 0 used to leave the robot driving, fed by the PULSEs that followed.
#include <gtest/gtest.h>

#include "arcos_peer.hpp"
#include "sightline/robot/arcos_client.hpp"
#include "sightline/robot/arcos_codec.hpp"

using namespace sightline::robot;
using namespace sightline::robot::arcos;

namespace {
void syncUpForStopRepeat(ArcosClientSession& s) {
  s.start(0);
  sightline::test::sent(s);
  sightline::test::reply(s, SYNC0, 0);
  sightline::test::reply(s, SYNC1, 0);
  sightline::test::reply(s, makeSync2Reply({"sightline-sim", "Pioneer", "p3dx-sh"}), 0);
  sightline::test::sent(s);
  sightline::test::reply(s, sightline::test::sip(), 0);
}
}  // namespace

TEST(ArcosStopRepeat, aStopIsRepeatedForHalfASecond_thenPulses) {
  ArcosClientSession s;
  syncUpForStopRepeat(s);
  ASSERT_TRUE(s.ready());
  s.setCommand({0.3, 0}, 1.0);
  sightline::test::sent(s);
  s.setCommand({0, 0}, 1.2);  // the stick released
  auto p = sightline::test::sent(s);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].type, VEL);
  EXPECT_EQ(decodeIntArg(p[0]), 0);
  int stops = 0, pulses = 0, moving = 0;
  double lastStop = 0;
  for (double t = 1.22; t < 3.0; t += 0.02) {
    s.tick(t);
    for (const auto& k : sightline::test::sent(s)) {
      if (k.type == VEL && decodeIntArg(k) == 0) ++stops, lastStop = t;
      if (k.type == VEL && decodeIntArg(k) != 0) ++moving;
      if (k.type == PULSE) ++pulses;
    }
  }
  EXPECT_EQ(moving, 0);
  EXPECT_GE(stops, 4);          // every 0.1 s for 0.5 s
  EXPECT_LE(lastStop, 1.2 + 0.5 + 0.02);
  EXPECT_GE(pulses, 2);         // then PULSE again, as ARIA does when stopped
}

TEST(ArcosStopRepeat, motionIsNotRepeatedFasterThanTheKeepAlive) {
  ArcosClientSession s;
  syncUpForStopRepeat(s);
  s.setCommand({0.3, 0}, 1.0);
  sightline::test::sent(s);
  int vel = 0;
  for (double t = 1.02; t < 2.0; t += 0.02) {
    s.tick(t);
    for (const auto& k : sightline::test::sent(s)) vel += k.type == VEL;
  }
  EXPECT_LE(vel, 3);  // 0.4 s keep-alive: at 1.4 and 1.8
}
