// Li et al.'s Tables 1 and 2 (seed 001) in the simulator: four-spot ranging
// inside the visual domain within the paper's 5 %, the ceiling camera fixing
// the robot within 2 cm, and the set-ups' scenario files in resources/.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "sightline/eval/li_four_spot.hpp"
#include "sightline/geometry/four_spot_ground.hpp"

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

TEST(LiFourSpot, AGroundModelFromTheFoundSpotsAgreesWithTheTrueCamera) {
  const sim::Scenario s = eval::liRigScenario();
  const eval::LiRigRun run = eval::runLiTable2(s);
  ASSERT_TRUE(run.spots.spots) << run.error;
  FourSpotCalibration cal;
  cal.spots = *run.spots.spots;
  cal.halfSpacing_m = 0.5 * s.laserRig.spacing_m;
  cal.rigY_m = s.laserRig.y_m;
  cal.width = s.camera.width, cal.height = s.camera.height;
  const FourSpotGroundModel model(s.camera, cal);
  const AnalyticGroundModel exact(s.camera);
  int compared = 0;
  double worst = 0;
  for (int v = 0; v < s.camera.height; v += 5)
    for (int u = 0; u < s.camera.width; u += 5) {
      if (!model.seesFloor(u, v)) continue;
      const FloorPoint a = exact.floorAtPixel(u, v), b = model.floorAtPixel(u, v);
      worst = std::max(worst, std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) / a.range_m());
      ++compared;
    }
  EXPECT_GT(compared, 5000);
  RecordProperty("worst_relative", std::to_string(worst));
  EXPECT_LT(worst, 0.01);  // spots found to ~0.1 px: under 1 % anywhere in the visual domain
}
