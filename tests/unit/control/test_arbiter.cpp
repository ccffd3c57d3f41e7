#include <gtest/gtest.h>

#include <limits>

#include "sightline/control/arbiter.hpp"

using namespace sightline;

TEST(Arbiter, estop_latchesUntilReleased) {
  Arbiter a;
  a.operatorCommand({0.2, 0.1}, 0.0);
  a.engageEstop();
  a.operatorCommand({0.3, 0.0}, 0.1);
  ArbiterOutput o = a.update(0.1);
  EXPECT_EQ(o.command, Twist{});
  EXPECT_EQ(o.reason, "e-stop");
  a.setMode(DriveMode::Autonomous);  // switching modes does not clear it either
  a.perceptionCommand({0.2, 0}, 1.0, 0.2);
  EXPECT_EQ(a.update(0.2).reason, "e-stop");
  a.releaseEstop();
  a.perceptionCommand({0.2, 0}, 1.0, 0.3);
  EXPECT_EQ(a.update(0.3).command.v_mps, 0.2);
}

TEST(Arbiter, staleOperatorInput_stopsManual) {
  Arbiter a;  // operatorStale_s = 0.5
  a.operatorCommand({0.2, 0.0}, 10.0);
  EXPECT_EQ(a.update(10.4).command.v_mps, 0.2);
  const ArbiterOutput o = a.update(10.6);
  EXPECT_EQ(o.command, Twist{});
  EXPECT_EQ(o.reason, "operator input stale");
}

TEST(Arbiter, stalePerception_stopsAutonomousAndAssisted) {
  Arbiter a;
  a.setMode(DriveMode::Autonomous);
  a.perceptionCommand({0.2, 0.3}, 1.0, 5.0);
  EXPECT_EQ(a.update(5.2).command, (Twist{0.2, 0.3}));
  EXPECT_EQ(a.update(5.6).reason, "perception stale");
  EXPECT_EQ(a.update(5.6).command, Twist{});
  a.setMode(DriveMode::Assisted);
  a.operatorCommand({0.2, 0.0}, 6.0);
  a.perceptionCommand({0.1, 0.0}, 1.0, 5.0);  // an old frame
  EXPECT_EQ(a.update(6.0).reason, "perception stale");
  EXPECT_EQ(a.update(6.0).command, Twist{});
}

TEST(Arbiter, assisted_brakesButNeverSpeedsUp_turningAllowed) {
  Arbiter a;
  a.setMode(DriveMode::Assisted);
  a.operatorCommand({0.4, 0.5}, 1.0);
  a.perceptionCommand({0.1, -1.0}, 0.25, 1.0);
  ArbiterOutput o = a.update(1.1);
  EXPECT_DOUBLE_EQ(o.command.v_mps, 0.1);
  EXPECT_DOUBLE_EQ(o.command.w_radps, 0.5);  // the operator steers, not the planner
  a.perceptionCommand({0.1, 0}, 7.0, 1.1);   // a scale above 1 is clamped: never faster
  EXPECT_DOUBLE_EQ(a.update(1.1).command.v_mps, 0.4);
  a.operatorCommand({-0.2, 0.0}, 1.2);       // reversing is not braked
  a.perceptionCommand({0, 0}, 0.0, 1.2);
  EXPECT_DOUBLE_EQ(a.update(1.2).command.v_mps, -0.2);
}

TEST(Arbiter, modeSwitch_dropsPreviousCommand) {
  Arbiter a;
  a.operatorCommand({0.2, 0.0}, 1.0);
  a.setMode(DriveMode::Assisted);
  a.perceptionCommand({0.1, 0}, 1.0, 1.0);
  EXPECT_EQ(a.update(1.1).command, Twist{});  // the manual command did not carry over
  a.setMode(DriveMode::Manual);
  EXPECT_EQ(a.update(1.1).command, Twist{});
  a.operatorCommand({0.2, 0.0}, 1.2);
  EXPECT_EQ(a.update(1.2).command.v_mps, 0.2);
  a.forgetCommands();
  EXPECT_EQ(a.update(1.2).command, Twist{});
}

TEST(Arbiter, limitsClamp_andNonFiniteInputIsIgnored) {
  Arbiter a({0.3, 1.0, 0.5, 0.5});
  a.operatorCommand({5.0, -9.0}, 0.0);
  EXPECT_EQ(a.update(0.0).command, (Twist{0.3, -1.0}));
  a.operatorCommand({std::numeric_limits<double>::quiet_NaN(), 0.0}, 0.1);
  EXPECT_EQ(a.update(0.1).command, (Twist{0.3, -1.0}));  // the NaN was dropped
  EXPECT_STREQ(toString(DriveMode::Assisted), "assisted");
}
