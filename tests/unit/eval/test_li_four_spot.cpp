// Li et al.'s Tables 1 and 2 (seed 001) in the simulator: four-spot ranging
// inside the visual domain within the paper's 5 %, the ceiling camera fixing
// the robot within 2 cm, and the set-ups' scenario files in resources/.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "sightline/eval/li_four_spot.hpp"

using namespace sightline;

TEST(LiFourSpot, Table2PositionsAreWithinFivePercentInsideTheVisualDomain) {
  const eval::LiRigRun run = eval::runLiTable2(eval::liRigScenario());
  ASSERT_TRUE(run.error.empty()) << run.error;
  ASSERT_TRUE(run.spots.spots);
  for (int i = 0; i < 4; ++i) EXPECT_LT((run.spots.spots->px[i] - run.spotTruth[i]).norm(), 1.0) << "spot " << i;
  EXPECT_NEAR(run.pitchSpots_deg, run.pitchTrue_deg, 0.2);
  ASSERT_EQ(run.rows.size(), 20u);
  int inside = 0;
  double worstEq7 = 0;
  for (const auto& r : run.rows) {
    ASSERT_TRUE(r.ours_cm) << r.label << ": " << r.error;
    if (!r.inVisualDomain) continue;
    ++inside;
    EXPECT_LT(r.err_pct, 5.0) << r.label;
    worstEq7 = std::max(worstEq7, r.eq7_pct);
  }
  EXPECT_GE(inside, 15);
  // Eq 7 as printed is a depth along the optical axis: on this pitched camera
  // it misses the near targets by more than the paper's 5 %.
  EXPECT_GT(worstEq7, 5.0);
}

TEST(LiFourSpot, ADistortedLensIsUndoneBeforeTheLines) {
  sim::Scenario s = eval::liRigScenario();
  s.camera.dist = {-0.05, 0.0, 0.0, 0.0, 0.0};
  const eval::LiRigRun run = eval::runLiTable2(s);
  ASSERT_TRUE(run.error.empty()) << run.error;
  for (const auto& r : run.rows)
    if (r.inVisualDomain) {
      EXPECT_LT(r.err_pct, 5.0) << r.label;
    }
}

TEST(LiFourSpot, CeilingCameraFixesTheRobotWithinTwoCentimetres) {
  const eval::LiCeilingRun run = eval::runLiTable1(eval::liCeilingScenario());
  ASSERT_TRUE(run.error.empty()) << run.error;
  ASSERT_EQ(run.robot.size(), eval::liCeilingRobotPoses().size());
  for (const auto& r : run.robot) {
    ASSERT_TRUE(r.ours_cm) << r.error;
    EXPECT_TRUE(r.inVisualDomain);
    EXPECT_LE((*r.ours_cm - r.truth_cm).norm(), 2.0) << r.truth_cm.transpose();
  }
  ASSERT_EQ(run.rows.size(), 3u);
  for (const auto& r : run.rows) {
    ASSERT_TRUE(r.ours_cm) << r.label << ": " << r.error;
    EXPECT_LT((*r.ours_cm - r.truth_cm).norm(), 5.0) << r.label;
  }
  EXPECT_FALSE(run.rows[2].inVisualDomain);  // Point III: beyond 3/5 of the image, as in the paper
}

TEST(LiFourSpot, ScenariosWithoutTheHardwareAreRefusedWithAReason) {
  sim::Scenario s = eval::liRigScenario();
  s.laserRig.enabled = false;
  EXPECT_NE(eval::runLiTable2(s).error.find("no laser_rig"), std::string::npos);
  s.overhead.enabled = false;
  EXPECT_NE(eval::runLiTable1(s).error.find("no overhead_camera"), std::string::npos);
}

TEST(LiFourSpot, TheScenarioFilesInResourcesAreTheBuiltInSetUps) {
  for (const auto& s : {eval::liRigScenario(), eval::liCeilingScenario()}) {
    const std::string path = std::string(SIGHTLINE_SOURCE_DIR) + "/resources/scenarios/" + s.name + ".json";
    std::string err;
    const auto loaded = sim::loadScenario(path, err);
    ASSERT_TRUE(loaded) << path << ": " << err;
    EXPECT_EQ(sim::scenarioToJson(*loaded), sim::scenarioToJson(s)) << path << " (regenerate: sightline-cli four-spot "
                                                                       "--write-scenarios resources/scenarios)";
  }
}
