// sightline-cli run: short closed-loop runs (a few simulated seconds at a small
// camera size): the files and keys it promises, determinism for a seed, a robot
// driven into a wall counted as a collision, bad arguments refused in one line.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sightline/eval/closed_loop_report.hpp"
#include "sightline/eval/closed_loop_run.hpp"
#include "sightline/sim/world.hpp"

#include "sightline/pipeline/pipeline.hpp"

namespace fs = std::filesystem;

namespace {

std::string runCli(const std::string& args, int& rc) {
  std::string out;
  FILE* p = popen((std::string(SIGHTLINE_CLI) + " run " + args + " 2>&1").c_str(), "r");
  if (!p) {
    rc = -1;
    return out;
  }
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  rc = pclose(p);
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path workDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sightline_e2e_run_" + name);
  fs::remove_all(d);
  return d;
}

const std::string kSmall = " --width 160 --height 120 ";

}  // namespace

TEST(RunCommand, writesSummaryWithExactlyTheDocumentedKeys_csvAndMap) {
  const fs::path d = workDir("keys");
  int rc = 0;
  const std::string out = runCli("--scenario corridor --minutes 0.05 --seed 2" + kSmall + "--out " + d.string(), rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  const std::set<std::string> want = {"sim_minutes", "collisions", "first_collision_s", "contact_s", "distance_m",
                                      "mean_speed_mps", "max_speed_mps", "min_clearance_m", "stuck_s",
                                      "coverage_fraction", "wall_s", "collision_causes"};
  EXPECT_EQ(keys, want);
  EXPECT_NEAR(j["sim_minutes"].get<double>(), 0.05, 1e-9);
  EXPECT_TRUE(j["first_collision_s"].is_null() || j["first_collision_s"].is_number());
  EXPECT_GT(j["wall_s"].get<double>(), 0.0);
  std::ifstream csv(d / "trajectory.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "t_s,x_m,y_m,theta_rad,v_mps,w_radps,mode,planner");
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_NE(line.find(",autonomous,"), std::string::npos) << line;  // --mode defaults to autonomous
  }
  EXPECT_EQ(rows, 61);  // 3 s at 20 Hz, both ends
  EXPECT_FALSE(cv::imread((d / "trajectory.png").string()).empty());
  fs::remove_all(d);
}

TEST(RunCommand, sameSeed_givesAnIdenticalTrajectory) {
  const fs::path a = workDir("seed_a"), b = workDir("seed_b");
  int rc = 0;
  const std::string args = "--scenario office --minutes 0.05 --seed 5" + kSmall;
  ASSERT_EQ((runCli(args + "--out " + a.string(), rc), rc), 0);
  ASSERT_EQ((runCli(args + "--out " + b.string(), rc), rc), 0);
  const std::string ta = slurp(a / "trajectory.csv");
  EXPECT_GT(ta.size(), 1000u);
  EXPECT_EQ(ta, slurp(b / "trajectory.csv"));
  auto ja = nlohmann::json::parse(slurp(a / "summary.json")), jb = nlohmann::json::parse(slurp(b / "summary.json"));
  ja.erase("wall_s");
  jb.erase("wall_s");
  EXPECT_EQ(ja, jb);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(RunCommand, robotDrivenIntoAWall_registersACollision) {
  // Perception blinded (nothing reaches the thresholds): the planner cruises
  // straight into the wall ahead of wall-close's start.
  const fs::path d = workDir("wall");
  int rc = 0;
  const std::string out = runCli("--scenario wall-close --minutes 0.08" + kSmall +
                                     "--set force.intensity_threshold=1.0 --set fusion.threshold=1.0 "
                                     "--set force.cruise_speed_mps=0.4 --out " + d.string(), rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  EXPECT_EQ(j["collisions"].get<int>(), 1) << j.dump();  // pinned against it: one event
  ASSERT_TRUE(j["first_collision_s"].is_number());
  EXPECT_LT(j["first_collision_s"].get<double>(), 4.0);
  // The bumper flag reaches the planner and the bump recovery: it backs off
  // instead of staying pinned (before issue 10's fix: contact for the whole run).
  EXPECT_GT(j["contact_s"].get<double>(), 0.0);
  EXPECT_LT(j["contact_s"].get<double>(), 1.0);
  EXPECT_LT(j["min_clearance_m"].get<double>(), 0.005);
  // Blinded perception: the wall's face was in view (its foot in the blind zone), never in the map.
  ASSERT_EQ(j["collision_causes"].size(), 1u) << j.dump();
  const auto& c = j["collision_causes"][0];
  EXPECT_EQ(c["obstacle"], "wall");
  EXPECT_TRUE(c["in_view"].get<bool>());
  EXPECT_FALSE(c["in_map"].get<bool>());
  EXPECT_EQ(c["cause"], "perception miss");
  EXPECT_NEAR(c["t_s"].get<double>(), j["first_collision_s"].get<double>(), 1e-9);
  fs::remove_all(d);
}

TEST(RunCommand, badArguments_areRefusedWithOneLine) {
  const std::string out = workDir("bad").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--minutes 1 --out " + out, "--scenario"},
      {"--scenario nowhere --minutes 1 --out " + out, "nowhere"},
      {"--scenario corridor --minutes -2 --out " + out, "--minutes"},
      {"--scenario corridor --minutes 1 --link carrier-pigeon --out " + out, "--link"},
      {"--scenario corridor --minutes 1 --width 320 --out " + out, "--height"},
      {"--scenario corridor --minutes 1 --set no.such.key=1 --out " + out, "no.such.key"},
      {"--scenario corridor --minutes 1 --mode sideways --out " + out, "--mode"},
      {"--scenario corridor --minutes 1 --hold 0.3 0 1 --out " + out, "--hold"},
      {"--scenario corridor --minutes 1 --hold fast --out " + out, "--hold"},
      {"--scenario assisted:twelve --minutes 1 --out " + out, "assisted:twelve"},
      {"--scenario corridor --minutes 1 --record-from 10 --out " + out, "--record"},
      {"--scenario corridor --minutes 1 --record-from soon --record " + out + "_rec --out " + out, "--record-from"},
  };
  for (const auto& [args, expect] : cases) {
    int rc = 0;
    const std::string msg = runCli(args, rc);
    EXPECT_NE(rc, 0) << args;
    EXPECT_LT(WEXITSTATUS(rc), 128) << args;
    EXPECT_NE(msg.find(expect), std::string::npos) << args << " -> " << msg;
    EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << args << " -> " << msg;
  }
  EXPECT_FALSE(fs::exists(out));
}

// --record-from: a late stretch of a run recorded without the frames before
// it; the run itself is the same as without recording.
TEST(RunCommand, recordFrom_recordsOnlyTheLateStretch_andLeavesTheRunUnchanged) {
  const fs::path plain = workDir("recfrom_plain"), out = workDir("recfrom"), rec = workDir("recfrom_rec");
  int rc = 0;
  const std::string base = "--scenario corridor --minutes 0.1 --seed 4" + kSmall;
  std::string msg = runCli(base + "--out " + plain.string(), rc);
  ASSERT_EQ(rc, 0) << msg;
  msg = runCli(base + "--record " + rec.string() + " --record-from 4 --out " + out.string(), rc);
  ASSERT_EQ(rc, 0) << msg;
  EXPECT_EQ(slurp(plain / "trajectory.csv"), slurp(out / "trajectory.csv"));
  // Poses from 4 s to the end (6 s) only.
  std::ifstream poses(rec / "poses.csv");
  ASSERT_TRUE(poses) << "no poses.csv in the recording";
  std::string line;
  std::getline(poses, line);  // header
  int frames = 0;
  double first = -1, last = -1;
  while (std::getline(poses, line)) {
    const auto c1 = line.find(','), c2 = line.find(',', c1 + 1);
    const double t = std::stod(line.substr(c1 + 1, c2 - c1 - 1));
    if (first < 0) first = t;
    last = t;
    ++frames;
  }
  EXPECT_GT(frames, 10);
  EXPECT_GE(first, 3.9);
  EXPECT_LE(first, 4.3);
  EXPECT_GT(last, 5.5);
  EXPECT_EQ(static_cast<long>(std::distance(fs::directory_iterator(rec / "images"), fs::directory_iterator{})), frames);
}

TEST(RunCommand, assistedRoomWithHeldForward_reproducesTheReportsSetUp) {
  // assisted:SEED is run-report's assisted room i = SEED - 1000: the robot faces an
  // obstacle 0.7-1.8 m away; --hold 0.3 is the operator holding forward.
  const fs::path d = workDir("assisted");
  int rc = 0;
  const std::string out = runCli("--scenario assisted:1002 --mode assisted --hold 0.3 --minutes 0.05" + kSmall +
                                     "--out " + d.string(), rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  EXPECT_GT(j["distance_m"].get<double>(), 0.05) << j.dump();  // it moved: the operator's forward reached the robot
  EXPECT_LE(j["max_speed_mps"].get<double>(), 0.31);          // never faster than held
  std::ifstream csv(d / "trajectory.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  EXPECT_NE(first.find("assisted"), std::string::npos) << first;
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))  // the temporary scenario file is gone
    EXPECT_EQ(e.path().filename().string().find("_assisted_1002.json"), std::string::npos) << e.path();
  fs::remove_all(d);
}

TEST(RunCommand, planner_setsPlannerKind_orIsRefusedWhenTheKeyIsAbsent) {
  int rc = 0;
  const fs::path d = workDir("planner");
  if (sightline::builtinParamTable().find("planner.kind") == nullptr) {
    const std::string msg = runCli("--scenario corridor --minutes 0.01 --planner force_field --out " + d.string(), rc);
    EXPECT_NE(rc, 0);
    EXPECT_NE(msg.find("planner.kind"), std::string::npos) << msg;
    EXPECT_NE(msg.find("does not have"), std::string::npos) << msg;
  } else {
    // The choice goes through the parameter table: an unknown planner is refused by key.
    const std::string msg = runCli("--scenario corridor --minutes 0.01 --planner no-such-planner --out " + d.string(), rc);
    EXPECT_NE(rc, 0);
    EXPECT_NE(msg.find("planner.kind"), std::string::npos) << msg;
  }
  EXPECT_FALSE(fs::exists(d / "summary.json"));
}

TEST(RunCommand, arcosLink_drivesTheSimulatedRobotThroughTheLoopbackServer) {
  // Not bit-exact (the command reaches the simulator in wall time), so only
  // that the loop closes over ARCOS: the planner's cruise moves the robot.
  const fs::path d = workDir("arcos");
  int rc = 0;
  const std::string out = runCli("--scenario corridor --minutes 0.1 --link arcos" + kSmall + "--out " + d.string(), rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  EXPECT_GT(j["distance_m"].get<double>(), 0.2) << j.dump();
  fs::remove_all(d);
}

// sightline-cli run-report with tiny durations: one planner x two scenarios,
// one random room, one assisted run; the markdown has a row per run and links
// figures that exist.
TEST(RunReportCommand, tinyReport_writesTableRowsAndFigures) {
  const fs::path d = workDir("report");
  std::string out;
  {
    FILE* p = popen((std::string(SIGHTLINE_CLI) + " run-report --out " + d.string() +
                     " --planner gap_waypoint --scenario doorways --scenario walker --minutes 0.03 --random 1"
                     " --random-minutes 0.03 --assisted 1 --assisted-seconds 2 --width 160 --height 120 2>&1")
                        .c_str(),
                    "r");
    ASSERT_NE(p, nullptr);
    std::array<char, 4096> buf{};
    while (fgets(buf.data(), buf.size(), p)) out += buf.data();
    ASSERT_EQ(pclose(p), 0) << out;
  }
  const std::string md = slurp(d / "closed_loop.md");
  for (const char* want : {"| gap_waypoint | doorways |", "| gap_waypoint | walker |", "| random:1 |",
                           "assisted:1000", "7 min 13 s", "--minutes 60",
                           // random:1's dotted carpet: no travel in its first seconds, and the summary says so
                           "averaged under 0.05 m/s in 1 of 1"})
    EXPECT_NE(md.find(want), std::string::npos) << want << "\n" << md;
  int figures = 0;
  for (size_t at = md.find("](figures/"); at != std::string::npos; at = md.find("](figures/", at + 1)) {
    const size_t end = md.find(')', at);
    EXPECT_TRUE(fs::exists(d / md.substr(at + 2, end - at - 2))) << md.substr(at, end - at);
    ++figures;
  }
  EXPECT_EQ(figures, 4);  // 2 scenarios + 1 random + 1 assisted
  fs::remove_all(d);
}

TEST(RunReportCommand, badArguments_areRefusedWithOneLine) {
  int rc = 0;
  std::string out;
  FILE* p = popen((std::string(SIGHTLINE_CLI) + " run-report --out /tmp/x --minutes -1 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  rc = pclose(p);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find("--minutes"), std::string::npos) << out;
  p = popen((std::string(SIGHTLINE_CLI) + " run-report --out " + workDir("report_bad").string() +
             " --scenario nowhere --planner force_field --random 0 --assisted 0 --minutes 0.01 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr);
  out.clear();
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  EXPECT_NE(pclose(p), 0);
  EXPECT_NE(out.find("nowhere"), std::string::npos) << out;
}

// Each planner on a closed-loop built-in it must pass (dead-end: a corridor
// that ends in a wall, boxes along it): 25 simulated seconds at 320x240, no
// collision, and it keeps moving (not spinning on the spot). One test per
// planner, so that each stays short and a failure names its planner.
namespace {
void plannerPassesTheDeadEnd(const char* kind) {
  sightline::eval::ClosedLoopRunSpec spec;
  spec.session.scenario = "dead-end";
  spec.session.simLink = "direct";
  spec.session.width = 320;
  spec.session.height = 240;
  spec.session.assignments = {std::string("planner.kind=") + kind};
  spec.minutes = 25.0 / 60.0;
  const sightline::eval::ClosedLoopRun run = sightline::eval::runClosedLoop(spec);
  ASSERT_EQ(run.error, "") << kind;
  EXPECT_EQ(run.planner, kind);
  const sightline::eval::ClosedLoopSummary s = run.summary();
  EXPECT_EQ(s.collisions, 0) << kind;
  EXPECT_GT(s.mean_speed_mps, 0.15) << kind;
  EXPECT_GT(s.coverage_fraction, 0.02) << kind;
  std::cout << "dead-end " << kind << ": " << s.distance_m << " m, mean " << s.mean_speed_mps << " m/s\n";
}
}  // namespace

TEST(ClosedLoopPlanners, forceField_onTheDeadEnd_noCollisionAndMoves) { plannerPassesTheDeadEnd("force_field"); }
TEST(ClosedLoopPlanners, gapWaypoint_onTheDeadEnd_noCollisionAndMoves) { plannerPassesTheDeadEnd("gap_waypoint"); }
TEST(ClosedLoopPlanners, polarHistogram_onTheDeadEnd_noCollisionAndMoves) {
  plannerPassesTheDeadEnd("polar_histogram");
}

// Assisted mode's reserve (assist.stop_distance_m) against what overhangs a
// floor contact: run-report's assisted room 1 puts an 11 cm ball in front of the
// robot, the operator holding forward. A ball's front is nearer than where its
// silhouette meets the floor (by ~9 cm from a camera 0.2 m high); with the old
// 4 cm reserve the robot crept up to it and touched it after 15 s.
namespace {
sightline::eval::ClosedLoopSummary heldForwardIntoTheBall(double reserve_m) {
  std::string err;
  const auto room = sightline::eval::assistedScenario(1001, err);
  EXPECT_TRUE(room) << err;
  if (!room) return {};
  const fs::path file = workDir("assisted_ball_" + std::to_string(reserve_m)) += ".json";
  std::ofstream(file) << sightline::sim::scenarioToJson(*room);
  sightline::eval::ClosedLoopRunSpec spec;
  spec.session.scenario = file.string();
  spec.session.simLink = "direct";
  spec.session.width = 320;
  spec.session.height = 240;
  if (reserve_m >= 0) spec.session.assignments = {"assist.stop_distance_m=" + std::to_string(reserve_m)};
  spec.minutes = 20.0 / 60.0;
  spec.mode = sightline::DriveMode::Assisted;
  spec.operatorInput = [](double) { return sightline::Twist{0.3, 0.0}; };
  const sightline::eval::ClosedLoopRun run = sightline::eval::runClosedLoop(spec);
  fs::remove(file);
  EXPECT_EQ(run.error, "");
  return run.error.empty() ? run.summary() : sightline::eval::ClosedLoopSummary{};
}
}  // namespace

TEST(ClosedLoopAssisted, heldForwardTowardABall_stopsShortOfWhatOverhangsItsContact) {
  const auto byDefault = heldForwardIntoTheBall(-1);
  EXPECT_EQ(byDefault.collisions, 0);
  EXPECT_GT(byDefault.distance_m, 0.3);  // it drove toward the ball before stopping
  const auto oldReserve = heldForwardIntoTheBall(0.04);
  EXPECT_GE(oldReserve.collisions, 1) << "the 4 cm reserve no longer touches the ball: the scene tests nothing";
}
