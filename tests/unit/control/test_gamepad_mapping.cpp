#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "sightline/control/gamepad_mapping.hpp"

using namespace sightline;

namespace {
// A pad with the default layout: forward on axis 1, turn on axis 0.
GamepadSnapshot pad(double fwdAxis, double turnAxis, bool deadman, bool estop = false) {
  GamepadMapping m;
  GamepadSnapshot s;
  s.axes.assign(6, 0.0);
  s.buttons.assign(15, false);
  s.axes[static_cast<std::size_t>(m.forwardAxis)] = fwdAxis;
  s.axes[static_cast<std::size_t>(m.turnAxis)] = turnAxis;
  s.buttons[static_cast<std::size_t>(m.deadmanButton)] = deadman;
  s.buttons[static_cast<std::size_t>(m.estopButton)] = estop;
  return s;
}
}  // namespace

TEST(GamepadShape, insideDeadzone_isZero) {
  EXPECT_EQ(shapeAxis(0.1, 0.15, 0.0), 0.0);
  EXPECT_EQ(shapeAxis(-0.15, 0.15, 0.5), 0.0);
}

TEST(GamepadShape, deadzoneEdge_isContinuousAndFullDeflectionReachesOne) {
  EXPECT_NEAR(shapeAxis(0.1501, 0.15, 0.0), 0.0, 1e-3);
  EXPECT_DOUBLE_EQ(shapeAxis(1.0, 0.15, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(shapeAxis(-1.0, 0.15, 0.7), -1.0);
  // Halfway between the edge and full deflection, linear gives one half.
  EXPECT_NEAR(shapeAxis(0.575, 0.15, 0.0), 0.5, 1e-12);
}

TEST(GamepadShape, expo_softensTheCentreAndKeepsTheSign) {
  const double lin = shapeAxis(0.5, 0.0, 0.0), cubic = shapeAxis(0.5, 0.0, 1.0), mid = shapeAxis(0.5, 0.0, 0.5);
  EXPECT_DOUBLE_EQ(lin, 0.5);
  EXPECT_DOUBLE_EQ(cubic, 0.125);
  EXPECT_DOUBLE_EQ(mid, 0.5 * 0.5 + 0.5 * 0.125);
  EXPECT_DOUBLE_EQ(shapeAxis(-0.5, 0.0, 1.0), -0.125);
  // Monotonic: more stick never gives less speed.
  double prev = -2;
  for (int i = -100; i <= 100; ++i) {
    const double y = shapeAxis(i / 100.0, 0.1, 0.6);
    EXPECT_GE(y, prev);
    prev = y;
  }
}

TEST(GamepadShape, nonFiniteOrOutOfRangeInput_isSafe) {
  EXPECT_EQ(shapeAxis(std::numeric_limits<double>::quiet_NaN(), 0.1, 0.3), 0.0);
  EXPECT_EQ(shapeAxis(std::numeric_limits<double>::infinity(), 0.1, 0.3), 0.0);
  EXPECT_DOUBLE_EQ(shapeAxis(3.0, 0.1, 0.3), 1.0);
}

TEST(GamepadTwist, stickUpAndLeft_isForwardAndCounterClockwise) {
  GamepadMapping m;
  const Twist t = gamepadTwist(m, pad(-1.0, -1.0, true));  // SDL: up and left are negative
  EXPECT_DOUBLE_EQ(t.v_mps, m.maxV_mps);
  EXPECT_DOUBLE_EQ(t.w_radps, m.maxW_radps);
  m.invertTurn = false;
  EXPECT_DOUBLE_EQ(gamepadTwist(m, pad(0, -1.0, true)).w_radps, -m.maxW_radps);
}

TEST(GamepadTwist, missingAxis_readsZero) {
  GamepadMapping m;
  m.forwardAxis = 40;
  EXPECT_EQ(gamepadTwist(m, pad(-1.0, 0, true)).v_mps, 0.0);
}

TEST(GamepadTeleop, withoutDeadman_nothingIsSent) {
  GamepadTeleop tp;
  const auto o = tp.update(pad(-1.0, 0, false), 0.0);
  EXPECT_FALSE(o.command.has_value());
  EXPECT_FALSE(tp.driving());
}

TEST(GamepadTeleop, deadmanHeld_sendsAndResendsAtThePeriod) {
  GamepadTeleop tp;
  tp.setResendPeriod(0.05);
  auto o = tp.update(pad(-1.0, 0, true), 0.0);
  ASSERT_TRUE(o.command);
  EXPECT_DOUBLE_EQ(o.command->v_mps, GamepadMapping{}.maxV_mps);
  EXPECT_FALSE(tp.update(pad(-1.0, 0, true), 0.01).command);  // unchanged and recent
  EXPECT_TRUE(tp.update(pad(-1.0, 0, true), 0.06).command);   // refreshed for the stale guard
  EXPECT_TRUE(tp.update(pad(-0.5, 0, true), 0.07).command);   // changed: sent at once
}

TEST(GamepadTeleop, deadmanRelease_sendsOneZeroAtOnce) {
  GamepadTeleop tp;
  tp.update(pad(-1.0, 0, true), 0.0);
  auto o = tp.update(pad(-1.0, 0, false),
                     0.02);  // stick still pushed, deadman let go
  ASSERT_TRUE(o.command);
  EXPECT_EQ(*o.command, Twist{});
  EXPECT_FALSE(tp.driving());
  EXPECT_FALSE(tp.update(pad(-1.0, 0, false), 0.2).command);  // only once
}

TEST(GamepadTeleop, unplugWhileDriving_sendsZero_unplugIdle_sendsNothing) {
  GamepadTeleop tp;
  tp.update(pad(-1.0, 0, true), 0.0);
  auto o = tp.disconnected();
  ASSERT_TRUE(o.command);
  EXPECT_EQ(*o.command, Twist{});
  EXPECT_FALSE(tp.disconnected().command);
}

TEST(GamepadTeleop, estopButton_engagesAndDeadmanMustBeRepressed) {
  GamepadTeleop tp;
  tp.update(pad(-1.0, 0, true), 0.0);
  auto o = tp.update(pad(-1.0, 0, true, true), 0.02);
  EXPECT_TRUE(o.estop);
  ASSERT_TRUE(o.command);
  EXPECT_EQ(*o.command, Twist{});
  // Still holding the deadman and the stick: nothing drives.
  EXPECT_FALSE(tp.update(pad(-1.0, 0, true, false), 0.5).command);
  EXPECT_TRUE(tp.awaitingDeadmanRelease());
  // Holding the e-stop button is one press, not many.
  EXPECT_FALSE(tp.update(pad(-1.0, 0, true, false), 0.6).estop);
  tp.update(pad(-1.0, 0, false), 0.7);  // let go
  EXPECT_FALSE(tp.awaitingDeadmanRelease());
  auto again = tp.update(pad(-1.0, 0, true), 0.8);
  ASSERT_TRUE(again.command);
  EXPECT_GT(again.command->v_mps, 0.0);
}

TEST(GamepadTeleop, externalEstop_locksUntilDeadmanReleased) {
  GamepadTeleop tp;
  tp.update(pad(-1.0, 0, true), 0.0);
  EXPECT_TRUE(tp.estopEngaged().command);
  EXPECT_FALSE(tp.update(pad(-1.0, 0, true), 0.1).command);
  tp.update(pad(0, 0, false), 0.2);
  EXPECT_TRUE(tp.update(pad(-1.0, 0, true), 0.3).command);
}

TEST(GamepadMappingJson, roundTrip_keepsEveryField) {
  GamepadMapping m;
  m.forwardAxis = 3;
  m.invertForward = false;
  m.turnAxis = 2;
  m.deadzone = 0.2;
  m.expo = 0.8;
  m.maxV_mps = 0.5;
  m.maxW_radps = 2.0;
  m.deadmanButton = 4;
  m.estopButton = 0;
  GamepadMapping back;
  ASSERT_EQ(fromJson(toJson(m), back), "");
  EXPECT_EQ(back, m);
}

TEST(GamepadMappingJson, badField_isRejectedByNameAndLeavesTheMappingUnchanged) {
  GamepadMapping m;
  m.deadzone = 0.3;
  const GamepadMapping before = m;
  auto j = toJson(GamepadMapping{});
  j["deadzone"] = 1.5;
  EXPECT_NE(fromJson(j, m).find("deadzone"), std::string::npos);
  j = toJson(GamepadMapping{});
  j["deadmanButton"] = "LB";
  EXPECT_NE(fromJson(j, m).find("deadmanButton"), std::string::npos);
  j = toJson(GamepadMapping{});
  j["turbo"] = true;
  EXPECT_NE(fromJson(j, m).find("turbo"), std::string::npos);
  j = toJson(GamepadMapping{});
  j["estopButton"] = j["deadmanButton"];
  EXPECT_NE(fromJson(j, m).find("estopButton"), std::string::npos);
  EXPECT_NE(fromJson(nlohmann::json::array(), m), "");
  j = toJson(GamepadMapping{});
  j["format"] = "sightline-preset";
  EXPECT_NE(fromJson(j, m).find("format"), std::string::npos);
  EXPECT_EQ(m, before);
}

TEST(GamepadMappingJson, missingFields_keepDefaults) {
  GamepadMapping m;
  ASSERT_EQ(fromJson(nlohmann::json{{"expo", 0.0}}, m), "");
  EXPECT_EQ(m.expo, 0.0);
  EXPECT_EQ(m.deadmanButton, GamepadMapping{}.deadmanButton);
}
