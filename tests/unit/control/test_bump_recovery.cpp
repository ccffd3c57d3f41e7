#include <gtest/gtest.h>

#include "sightline/control/bump_recovery.hpp"

using namespace sightline;

TEST(BumpRecovery, bumpWhilePushingForward_backsOffThenTurnsAwayThenReturnsControl) {
  BumpRecovery r;  // 0.1 m at 0.12 m/s, 1.2 rad at 1 rad/s, settle 0.3 s
  Twist out;
  EXPECT_FALSE(r.update(false, {0.3, 0}, 1, 0.0, out));
  ASSERT_TRUE(r.update(true, {0.3, 0}, -1, 0.05, out));  // contact while driving forward
  EXPECT_LT(out.v_mps, 0.0);
  EXPECT_EQ(out.w_radps, 0.0);
  EXPECT_EQ(r.recoveries(), 1);
  double t = 0.05;
  double backed = 0, turned = 0;
  bool sawTurn = false;
  while (t < 10 && r.update(false, out, -1, t += 0.05, out)) {
    backed += out.v_mps * 0.05;
    turned += out.w_radps * 0.05;
    if (out.w_radps != 0) {
      sawTurn = true;
      EXPECT_LT(out.w_radps, 0.0);  // toward the freer side given
      EXPECT_EQ(out.v_mps, 0.0);
    }
  }
  EXPECT_TRUE(sawTurn);
  EXPECT_NEAR(backed, -0.10 - 0.006, 0.015);
  EXPECT_NEAR(turned, -1.2, 0.1);
  EXPECT_LT(t, 3.0);  // bounded: control comes back
  EXPECT_EQ(r.phase(), BumpRecovery::Phase::Idle);
}

TEST(BumpRecovery, bumpWhileReversing_pullsForward_andStillTouchingRepeats) {
  BumpRecovery r;
  Twist out;
  ASSERT_TRUE(r.update(true, {-0.2, 0}, 1, 0.0, out));
  EXPECT_GT(out.v_mps, 0.0);
  double t = 0;
  // Run to the settling phase, then report contact again: it starts over.
  while (r.phase() != BumpRecovery::Phase::Settling && t < 10) r.update(false, out, 1, t += 0.05, out);
  ASSERT_EQ(r.phase(), BumpRecovery::Phase::Settling);
  ASSERT_TRUE(r.update(true, out, 1, t += 0.05, out));
  EXPECT_EQ(r.phase(), BumpRecovery::Phase::Backing);
  EXPECT_EQ(r.recoveries(), 2);
}

TEST(BumpRecovery, deterministic_sameInputsSameCommands) {
  BumpRecovery a, b;
  Twist oa, ob;
  for (int i = 0; i < 80; ++i) {
    const bool c = i == 3 || i == 40;
    const bool ra = a.update(c, oa, 1, 0.05 * i, oa), rb = b.update(c, ob, 1, 0.05 * i, ob);
    ASSERT_EQ(ra, rb);
    ASSERT_EQ(oa, ob);
  }
}
