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
  EXPECT_EQ(a.releaseEstop(), EstopState::Off);  // the operator input had gone stale: nothing held
  a.perceptionCommand({0.2, 0}, 1.0, 0.3);
  // Autonomous motion does not resume by itself: the mode must be selected again.
  EXPECT_EQ(a.update(0.3).command, Twist{});
  EXPECT_FALSE(a.autonomousArmed());
  a.setMode(DriveMode::Autonomous);
  a.perceptionCommand({0.2, 0}, 1.0, 0.4);
  EXPECT_EQ(a.update(0.4).command.v_mps, 0.2);
}

TEST(Arbiter, estopRelease_withDriveKeyHeld_needsZeroInputFirst) {
  Arbiter a;
  a.operatorCommand({0.3, 0.0}, 1.0);
  a.engageEstop();
  a.operatorCommand({0.3, 0.0}, 1.1);  // still held
  EXPECT_EQ(a.releaseEstop(), EstopState::Rearming);
  EXPECT_FALSE(a.estopped());
  for (double t = 1.15; t < 2.0; t += 0.05) {
    a.operatorCommand({0.3, 0.0}, t);  // held all along: never drives off
    const ArbiterOutput o = a.update(t);
    EXPECT_EQ(o.command, Twist{}) << t;
    EXPECT_NE(o.reason.find("re-arm"), std::string::npos);
  }
  a.operatorCommand({}, 2.0);  // let go
  EXPECT_EQ(a.estopState(), EstopState::Off);
  EXPECT_EQ(a.update(2.0).command, Twist{});
  a.operatorCommand({0.3, 0.0}, 2.1);  // a deliberate new press drives
  EXPECT_DOUBLE_EQ(a.update(2.1).command.v_mps, 0.3);
}

TEST(Arbiter, estopRearm_completesWhenInputGoesStale_andReleaseWhileOffIsNoop) {
  Arbiter a;  // operatorStale_s = 0.5
  EXPECT_EQ(a.releaseEstop(), EstopState::Off);
  a.operatorCommand({0.2, 0.0}, 1.0);
  a.engageEstop();
  EXPECT_EQ(a.releaseEstop(), EstopState::Rearming);
  EXPECT_EQ(a.update(1.2).command, Twist{});
  EXPECT_EQ(a.update(1.7).command, Twist{});  // the input went quiet (a key released, its zero lost)
  EXPECT_EQ(a.estopState(), EstopState::Off);
  a.operatorCommand({0.2, 0.0}, 1.8);
  EXPECT_DOUBLE_EQ(a.update(1.8).command.v_mps, 0.2);
  a.engageEstop();  // engaging while re-arming latches again
  EXPECT_TRUE(a.estopped());
}

TEST(Arbiter, estopInAutonomous_releaseNeverResumesUntilReselected) {
  Arbiter a;
  a.setMode(DriveMode::Autonomous);
  a.perceptionCommand({0.3, 0.1}, 1.0, 1.0);
  EXPECT_EQ(a.update(1.0).command, (Twist{0.3, 0.1}));
  a.engageEstop();
  EXPECT_EQ(a.releaseEstop(), EstopState::Off);
  for (double t = 1.1; t < 3.0; t += 0.1) {
    a.perceptionCommand({0.3, 0.1}, 1.0, t);
    EXPECT_EQ(a.update(t).command, Twist{}) << t;
  }
  EXPECT_NE(a.update(3.0).reason.find("select autonomous again"), std::string::npos);
  a.setMode(DriveMode::Autonomous);  // re-selected (already the mode): armed
  EXPECT_EQ(a.update(3.0).command, Twist{});  // the command from before the re-selection is dropped
  a.perceptionCommand({0.3, 0.1}, 1.0, 3.1);
  EXPECT_EQ(a.update(3.1).command, (Twist{0.3, 0.1}));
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
