#include <gtest/gtest.h>

#include <cmath>

#include "sightline/sim/sim_robot.hpp"

using namespace sightline;
using namespace sightline::sim;

namespace {

RobotSpec quickSpec() {
  RobotSpec s;
  s.maxAcc_mps2 = 1000;  // effectively instantaneous
  s.maxWAcc_radps2 = 1000;
  return s;
}

void run(SimRobot& r, double seconds, double dt = 0.02) {
  const int n = static_cast<int>(std::lround(seconds / dt));
  for (int i = 0; i < n; ++i) r.step(dt);
}

}  // namespace

TEST(SimRobot, drivingStraight_atV_forT_movesVTimesT) {
  World w;
  SimRobot r(w, quickSpec(), {1.0, 2.0, M_PI / 2});
  r.setCommand({0.3, 0.0});
  run(r, 2.0);
  EXPECT_NEAR(r.truePose().x_m, 1.0, 1e-6);
  EXPECT_NEAR(r.truePose().y_m, 2.0 + 0.6, 1e-3);
  EXPECT_NEAR(r.time_s(), 2.0, 1e-9);
  EXPECT_EQ(r.collisions(), 0);
}

TEST(SimRobot, turningInPlace_atW_forT_turnsWTimesT) {
  World w;
  SimRobot r(w, quickSpec(), {});
  r.setCommand({0.0, 1.0});
  run(r, 1.0);
  EXPECT_NEAR(r.truePose().theta_rad, 1.0, 1e-3);
  EXPECT_NEAR(r.truePose().x_m, 0.0, 1e-9);
}

TEST(SimRobot, command_isClampedToTheSpeedLimits) {
  World w;
  RobotSpec spec;
  SimRobot r(w, spec, {});
  r.setCommand({10.0, -10.0});
  EXPECT_EQ(r.command().v_mps, spec.maxV_mps);
  EXPECT_EQ(r.command().w_radps, -spec.maxW_radps);
  r.setCommand({std::nan(""), 1.0});
  EXPECT_EQ(r.command().v_mps, 0.0);
}

TEST(SimRobot, accelerationLimit_isRespected) {
  World w;
  RobotSpec spec;
  spec.maxAcc_mps2 = 0.5;
  SimRobot r(w, spec, {});
  r.setCommand({0.5, 0.0});
  double prev = 0;
  for (int i = 0; i < 20; ++i) {
    r.step(0.02);
    EXPECT_LE(r.velocity().v_mps - prev, 0.5 * 0.02 + 1e-9);
    prev = r.velocity().v_mps;
  }
  EXPECT_NEAR(r.velocity().v_mps, 0.2, 1e-9);         // 0.4 s at 0.5 m/s^2
  EXPECT_NEAR(r.truePose().x_m, 0.5 * 0.5 * 0.16, 2e-3);  // s = a t^2 / 2
}

TEST(SimRobot, drivingIntoAWall_stopsAtTheWall_andCountsOneCollision) {
  World w;
  w.walls.push_back({{1.0, -2.0}, {1.0, 2.0}, 0.5, {}});
  RobotSpec spec = quickSpec();
  SimRobot r(w, spec, {});
  r.setCommand({0.4, 0.0});
  run(r, 5.0);
  EXPECT_NEAR(r.truePose().x_m, 1.0 - spec.radius_m, 2e-3);
  EXPECT_LE(r.truePose().x_m, 1.0 - spec.radius_m);
  EXPECT_TRUE(r.inCollision());
  EXPECT_EQ(r.collisions(), 1);
  EXPECT_EQ(r.velocity().v_mps, 0.0);
  // Still pushing: the same contact, no new count.
  run(r, 1.0);
  EXPECT_EQ(r.collisions(), 1);
  // Back off, then drive in again: a second onset.
  r.setCommand({-0.3, 0.0});
  run(r, 1.0);
  EXPECT_FALSE(r.inCollision());
  EXPECT_LT(r.truePose().x_m, 0.6);
  r.setCommand({0.4, 0.0});
  run(r, 3.0);
  EXPECT_EQ(r.collisions(), 2);
}

TEST(SimRobot, obstacles_ofEveryKind_blockTheRobot) {
  for (int kind = 0; kind < 3; ++kind) {
    World w;
    if (kind == 0) {
      Box b;
      b.centre = {1.0, 0.05};
      b.yaw_rad = 0.3;
      w.boxes.push_back(b);
    } else if (kind == 1) {
      w.cylinders.push_back({{1.0, 0.0}, 0.1, 0.3, {}});
    } else {
      w.balls.push_back({{1.0, 0.0}, 0.05, {}});
    }
    SimRobot r(w, quickSpec(), {});
    r.setCommand({0.5, 0.0});
    run(r, 4.0);
    EXPECT_EQ(r.collisions(), 1) << kind;
    EXPECT_LT(r.truePose().x_m, 1.0 - 0.12) << kind;
    EXPECT_FALSE(discCollides(w, r.truePose().x_m, r.truePose().y_m, 0.12)) << kind;
  }
}

TEST(SimRobot, discCollides_detectsOverlapWithEachKind_andNotClearance) {
  World w;
  w.walls.push_back({{0, 1}, {2, 1}, 0.5, {}});
  Box b;
  b.centre = {3, 0};
  b.sx_m = 0.4, b.sy_m = 0.2;
  w.boxes.push_back(b);
  w.cylinders.push_back({{0, -2}, 0.1, 0.5, {}});
  w.balls.push_back({{-2, 0}, 0.05, {}});
  EXPECT_TRUE(discCollides(w, 1.0, 0.9, 0.12));
  EXPECT_FALSE(discCollides(w, 1.0, 0.85, 0.12));
  EXPECT_TRUE(discCollides(w, 3.0 - 0.2 - 0.1, 0.0, 0.12));
  EXPECT_FALSE(discCollides(w, 3.0 - 0.2 - 0.13, 0.0, 0.12));
  EXPECT_TRUE(discCollides(w, 0.0, -2.0 + 0.2, 0.12));
  EXPECT_FALSE(discCollides(w, 0.0, -2.0 + 0.23, 0.12));
  EXPECT_TRUE(discCollides(w, -2.0 + 0.16, 0.0, 0.12));
  EXPECT_FALSE(discCollides(w, -2.0 + 0.18, 0.0, 0.12));
}

TEST(SimRobot, odometry_driftsFromTruth_withinAPlausibleBound_deterministicPerSeed) {
  World w;
  RobotSpec spec;
  auto drive = [&](std::uint64_t seed) {
    SimRobot r(w, spec, {}, seed);
    r.setCommand({0.3, 0.2});
    run(r, 10.0);
    return r;
  };
  const SimRobot a = drive(5), b = drive(5), c = drive(6);
  const double err = std::hypot(a.odomPose().x_m - a.truePose().x_m, a.odomPose().y_m - a.truePose().y_m);
  EXPECT_GT(err + std::abs(wrapAngle(a.odomPose().theta_rad - a.truePose().theta_rad)), 1e-4);
  EXPECT_LT(err, 0.15 * 3.0);  // well under 15 % of the 3 m travelled
  EXPECT_EQ(a.odomPose(), b.odomPose());
  EXPECT_NE(a.odomPose(), c.odomPose());
  EXPECT_EQ(a.truePose(), c.truePose());  // noise never touches the true motion
}

TEST(SimRobot, resetOdometry_setsOdometryToTheTruePose) {
  World w;
  SimRobot r(w, RobotSpec{}, {});
  r.setCommand({0.3, 0.5});
  run(r, 3.0);
  r.resetOdometry();
  EXPECT_EQ(r.odomPose(), r.truePose());
}
