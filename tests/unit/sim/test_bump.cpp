// Bump and stall sensing: the simulated robot's bumpers and wheel stall, and
// what DirectSimLink and the ARCOS server's SIP report while in contact.
#include <gtest/gtest.h>

#include "sightline/robot/arcos_codec.hpp"
#include "sightline/sim/arcos_server.hpp"
#include "sightline/sim/direct_link.hpp"
#include "sightline/sim/sim_robot.hpp"

using namespace sightline;
using namespace sightline::sim;

namespace {

World wallAhead() {
  World w;
  w.walls.push_back({{0.5, -2.0}, {0.5, 2.0}, 0.5, {}});
  w.walls.push_back({{-0.5, 2.0}, {-0.5, -2.0}, 0.5, {}});
  return w;
}
void run(SimRobot& r, double s) {
  for (int i = 0; i < static_cast<int>(s / 0.02 + 0.5); ++i) r.step(0.02);
}

}  // namespace

TEST(Bump, pushingIntoAWall_pressesTheFrontBumper_andStalls_untilTheRobotBacksOff) {
  const World w = wallAhead();
  SimRobot r(w, RobotSpec{}, {});
  EXPECT_FALSE(r.bumpState().bumped());
  r.setCommand({0.3, 0});
  run(r, 3.0);
  BumpState b = r.bumpState();
  EXPECT_TRUE(b.front);
  EXPECT_FALSE(b.rear);
  EXPECT_TRUE(b.stalled);
  // Stopped against the wall: still touching (bumper pressed), no longer pushing.
  r.setCommand({});
  run(r, 0.5);
  b = r.bumpState();
  EXPECT_TRUE(b.front);
  EXPECT_FALSE(b.stalled);
  EXPECT_TRUE(r.inContact());
  // Turning in place while touching keeps the bumper pressed.
  r.setCommand({0, 1.0});
  run(r, 0.3);
  EXPECT_TRUE(r.bumpState().bumped());
  // Backing off a few centimetres releases it (after the hold time).
  r.setCommand({-0.2, 0});
  run(r, 0.5);
  b = r.bumpState();
  EXPECT_FALSE(b.bumped());
  EXPECT_FALSE(b.stalled);
  EXPECT_FALSE(r.inContact());
  EXPECT_EQ(r.collisions(), 1);
  EXPECT_GT(r.contactTime_s(), 0.8);  // pushing, standing and turning
}

TEST(Bump, reversingIntoAWall_pressesTheRearBumper) {
  const World w = wallAhead();
  SimRobot r(w, RobotSpec{}, {});
  r.setCommand({-0.3, 0});
  run(r, 3.0);
  const BumpState b = r.bumpState();
  EXPECT_TRUE(b.rear);
  EXPECT_FALSE(b.front);
  EXPECT_TRUE(b.stalled);
}

TEST(Bump, directLink_reportsBumpAndStall_whileInContact) {
  Scenario s;
  s.camera = defaultSimCamera();
  s.world = wallAhead();
  auto sim = std::make_shared<Simulation>(s);
  DirectSimLink link(sim);
  std::string err;
  ASSERT_TRUE(link.connect(err)) << err;
  EXPECT_FALSE(link.status().bumped);
  link.sendVelocity({0.3, 0});
  for (int i = 0; i < 150; ++i) sim->step(0.02);
  RobotStatus st = link.status();
  EXPECT_TRUE(st.bumped);
  EXPECT_TRUE(st.bumpedFront);
  EXPECT_FALSE(st.bumpedRear);
  EXPECT_TRUE(st.stalled);
  EXPECT_EQ(st.collisions, 1);
  link.sendVelocity({});
  for (int i = 0; i < 25; ++i) sim->step(0.02);
  st = link.status();
  EXPECT_TRUE(st.bumped);  // still touching
  EXPECT_FALSE(st.stalled);
  link.sendVelocity({-0.2, 0});
  for (int i = 0; i < 25; ++i) sim->step(0.02);
  st = link.status();
  EXPECT_FALSE(st.bumped);
  EXPECT_FALSE(st.stalled);
}

TEST(Bump, arcosSip_carriesStallAndBumperBits_asProtocolsMdLaysThemOut) {
  using namespace robot::arcos;
  ArcosServerSession session{ArcosServerConfig{}};
  auto decode = [&](const BumpState& b) {
    const robot::Bytes bytes = session.makeSip(Odometry{}, b);
    std::vector<Packet> pk;
    PacketReceiver rx;
    rx.feed(bytes.data(), bytes.size(), pk);
    EXPECT_EQ(pk.size(), 1u);
    const auto sip = decodeSip(pk.at(0));
    EXPECT_TRUE(sip.has_value());
    return *sip;
  };
  Sip none = decode({});
  EXPECT_FALSE(none.leftStall() || none.rightStall() || none.frontBumped() || none.rearBumped());
  Sip pushing = decode({true, true, false});
  EXPECT_TRUE(pushing.leftStall());
  EXPECT_TRUE(pushing.rightStall());
  EXPECT_TRUE(pushing.frontBumped());
  EXPECT_FALSE(pushing.rearBumped());
  Sip rear = decode({false, false, true});
  EXPECT_FALSE(rear.leftStall());
  EXPECT_TRUE(rear.rearBumped());
  EXPECT_FALSE(rear.frontBumped());
}
