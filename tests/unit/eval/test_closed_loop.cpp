// Closed-loop metrics on the real simulator: contact events, clearance,
// stuck time and coverage.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sightline/eval/closed_loop.hpp"
#include "sightline/sim/simulation.hpp"

using namespace sightline;

namespace {

// A 4 m x 2 m room; the robot at the origin faces the wall at x = 1.
sim::Scenario room() {
  sim::Scenario s = *sim::builtinScenario("corridor");
  s.world = sim::World{};
  const Eigen::Vector2d a(-3, -1), b(1, -1), c(1, 1), d(-3, 1);
  s.world.walls = {{a, b}, {b, c}, {c, d}, {d, a}};
  s.start = Pose2D{0, 0, 0};
  s.robot.odomNoiseV = s.robot.odomNoiseW = 0;
  return s;
}

// Drives the simulator with `cmd` for `duration_s`, sampling at 20 Hz.
eval::ClosedLoopRecorder drive(sim::Simulation& sim, const Twist& cmd, double duration_s) {
  eval::ClosedLoopRecorder rec(sim.scenario().world, sim.scenario().robot.radius_m, sim.truePose());
  sim.setCommand(cmd);
  for (int k = 0; k * 0.05 <= duration_s + 1e-9; ++k) {
    if (k > 0)
      for (int i = 0; i < 5; ++i) sim.step(0.01);
    rec.record(k * 0.05, sim.truePose(), cmd, sim.inCollision(), "manual", "force_field");
  }
  return rec;
}

}  // namespace

TEST(ClosedLoop, footprintClearance_isTheGapBetweenDiscAndNearestObstacle) {
  const sim::Scenario s = room();
  EXPECT_NEAR(eval::footprintClearance_m(s.world, 0, 0, 0.12), 1.0 - 0.12, 1e-9);
  EXPECT_NEAR(eval::footprintClearance_m(s.world, 0.5, 0.8, 0.1), 0.1, 1e-9);  // 0.2 from the y = 1 wall
  sim::World w;
  w.cylinders.push_back({Eigen::Vector2d(2, 0), 0.1, 0.5});
  EXPECT_NEAR(eval::footprintClearance_m(w, 0, 0, 0.12), 2 - 0.1 - 0.12, 1e-9);
  EXPECT_LT(eval::footprintClearance_m(w, 1.9, 0, 0.12), 0);  // overlap is negative
}

TEST(ClosedLoop, robotDrivenIntoAWall_isOneCollisionEventWithContactAndStuckTime) {
  sim::Simulation sim(room());
  // 0.88 m to the wall at 0.4 m/s: contact after about 2.3 s, then pinned for the rest.
  const auto rec = drive(sim, {0.4, 0}, 6.0);
  const eval::ClosedLoopSummary s = rec.summary(1.0);
  EXPECT_EQ(s.collisions, 1);  // pinned for seconds is one event, not one per tick
  ASSERT_TRUE(s.first_collision_s.has_value());
  EXPECT_GT(*s.first_collision_s, 1.8);
  EXPECT_LT(*s.first_collision_s, 3.0);
  EXPECT_GT(s.contact_s, 2.5);
  EXPECT_GT(s.stuck_s, 2.5);  // forward commanded, no motion
  EXPECT_NEAR(s.min_clearance_m, 0.0, 0.003);
  EXPECT_NEAR(s.distance_m, 0.88, 0.02);
  EXPECT_NEAR(s.max_speed_mps, 0.4, 0.01);
  EXPECT_NEAR(s.sim_minutes, 0.1, 1e-9);
  EXPECT_EQ(rec.collisionPoints().size(), 1u);
}

TEST(ClosedLoop, turningInPlace_isNoCollisionAndNotStuck) {
  sim::Simulation sim(room());
  const auto s = drive(sim, {0, 1.0}, 3.0).summary(1.0);
  EXPECT_EQ(s.collisions, 0);
  EXPECT_FALSE(s.first_collision_s.has_value());
  EXPECT_DOUBLE_EQ(s.stuck_s, 0.0);
  EXPECT_NEAR(s.distance_m, 0.0, 1e-6);
  EXPECT_NEAR(s.min_clearance_m, 0.88, 1e-6);
}

TEST(ClosedLoop, coverage_countsVisitedReachableCells) {
  sim::Simulation sim(room());
  const auto rec = drive(sim, {0.4, 0}, 3.0);
  // Reachable: 0.25 m cells of the 4 x 2 m room whose centre the 0.12 m footprint fits on.
  EXPECT_GT(rec.reachableCells(), 60);
  EXPECT_LE(rec.reachableCells(), 16 * 8);
  const auto s = rec.summary(1.0);
  // The robot crossed 4 or 5 cells of the reachable ones.
  EXPECT_NEAR(s.coverage_fraction, 4.5 / rec.reachableCells(), 1.0 / rec.reachableCells());
}

TEST(ClosedLoop, writers_produceTheDocumentedFiles_andNameAnUnwritablePath) {
  sim::Simulation sim(room());
  const auto rec = drive(sim, {0.4, 0}, 4.0);
  const auto dir = std::filesystem::temp_directory_path() / "sightline_closed_loop_test";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(rec.writeSummaryJson((dir / "summary.json").string(), 2.5), "");
  ASSERT_EQ(rec.writeTrajectoryCsv((dir / "trajectory.csv").string()), "");
  ASSERT_EQ(rec.writeTrajectoryPng((dir / "trajectory.png").string()), "");
  std::ifstream f(dir / "summary.json");
  const auto j = nlohmann::json::parse(f);
  for (const char* k : {"sim_minutes", "collisions", "first_collision_s", "distance_m", "mean_speed_mps",
                        "max_speed_mps", "min_clearance_m", "stuck_s", "coverage_fraction", "wall_s"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["collisions"], 1);
  EXPECT_DOUBLE_EQ(j["wall_s"].get<double>(), 2.5);
  std::ifstream csv(dir / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t_s,x_m,y_m,theta_rad,v_mps,w_radps,mode,planner");
  const cv::Mat png = cv::imread((dir / "trajectory.png").string());
  EXPECT_FALSE(png.empty());
  EXPECT_NE(rec.writeSummaryJson("/nonexistent-dir-xyz/summary.json", 1).find("nonexistent-dir-xyz"), std::string::npos);
  std::filesystem::remove_all(dir);
}
