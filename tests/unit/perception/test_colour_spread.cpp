// The colour detector's threshold from the floor's own spread
// (colour.spread_factor): a real floor's grain and a real camera's noise stay
// floor, a plain floor keeps Clarke's fixed threshold (seed 003 ch. 5), and
// what covers part of the safe region does not widen the threshold.
#include <gtest/gtest.h>

#include <cmath>

#include "scene.hpp"
#include "sightline/perception/detectors.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {
// The floor beyond the safe region (the band is the lower 15 %), clear of the box.
const cv::Rect kFarFloor(0, 20, 100, 150);
const cv::Rect kBox(125, 65, 70, 50);
}  // namespace

TEST(ColourSpreadThreshold, grainyFloor_staysFloorWithTheDefaults_whereTheFixedThresholdBreaksIt) {
  // Grain of 18 grey levels per component: D ~ 0.005 chi^2(3), so the fixed
  // 0.03 leaves about 11 % of such a floor above it.
  cv::Mat img = floorImage(320, 240, {120, 125, 130}, 18.0, 21);
  cv::rectangle(img, kBox, cv::Scalar(30, 40, 210), cv::FILLED);
  DetectorHarness h;
  h.p.set("colour.connected", 0);
  ColourDetector withSpread;
  const Evidence e1 = h.run(withSpread, img);
  EXPECT_LT(obstacleFraction(e1.map, kFarFloor), 0.025);
  EXPECT_GT(obstacleFraction(e1.map, kBox), 0.98);
  EXPECT_GT(e1.diagnostics.at("threshold"), 0.04);
  EXPECT_LE(e1.diagnostics.at("threshold"), 0.06);

  h.p.set("colour.spread_factor", 0);  // Clarke's fixed threshold
  ColourDetector fixed;
  const Evidence e0 = h.run(fixed, img);
  EXPECT_GT(obstacleFraction(e0.map, kFarFloor), 0.06);
  EXPECT_GT(obstacleFraction(e0.map, kBox), 0.98);
}

TEST(ColourSpreadThreshold, plainFloor_keepsTheFixedThreshold) {
  // A simulator-like floor (noise of 2 grey levels): nothing to widen.
  const cv::Mat img = floorImage(320, 240, {120, 125, 130}, 2.0, 22);
  DetectorHarness h;
  ColourDetector d;
  const Evidence e = h.run(d, img);
  EXPECT_DOUBLE_EQ(e.diagnostics.at("threshold"), h.p.values.get("colour.threshold"));
}

TEST(ColourSpreadThreshold, anObjectCoveringAFifthOfTheSafeRegion_doesNotWidenIt_whereAQuantileDoes) {
  // A plain floor; a grey object 60 grey levels brighter covers the left fifth
  // of the safe region (the learned mean moves 12 levels toward it), and one
  // 45 levels brighter stands farther away.
  cv::Mat img = floorImage(320, 240, {90, 95, 100}, 3.0, 23);
  const int bandTop = 240 - 36;
  img(cv::Rect(0, bandTop, 64, 36)).setTo(cv::Scalar(150, 155, 160));
  img(kBox).setTo(cv::Scalar(135, 140, 145));
  DetectorHarness h;
  h.p.set("colour.connected", 0);
  ColourDetector spread;
  const Evidence es = h.run(spread, img);
  EXPECT_LT(es.diagnostics.at("threshold"), 0.045);
  EXPECT_GT(obstacleFraction(es.map, kBox), 0.98);
  EXPECT_LT(obstacleFraction(es.map, kFarFloor), 0.01);

  h.p.set("colour.spread_factor", 0);
  h.p.set("colour.auto_quantile", 0.99);  // the quantile follows the object
  ColourDetector quantile;
  const Evidence eq = h.run(quantile, img);
  EXPECT_GT(eq.diagnostics.at("threshold"), 0.09);
  EXPECT_LT(obstacleFraction(eq.map, kBox), 0.02);
}

TEST(ColourBrightnessWeight, shadowOfTheFloorColour_isFloorWithAQuarterWeight_andBlackAndRedBoxesStayObstacle) {
  // The floor at 70 % of its light (a cast shadow, the far floor under a desk)
  // in the upper left; a black and a red box. Clarke's RGB distance calls the
  // shadow obstacle: all three components drop together, the step is along the
  // line through black and the floor colour.
  const cv::Scalar floor(120, 125, 130);
  cv::Mat img = floorImage(320, 240, floor, 2.0, 24);
  const cv::Rect shadow(0, 20, 110, 130), black(130, 40, 60, 50), red(220, 40, 60, 50);
  floorImage(320, 240, floor * 0.7, 2.0, 25)(shadow).copyTo(img(shadow));
  img(black).setTo(cv::Scalar(30, 30, 30));
  img(red).setTo(cv::Scalar(30, 40, 210));
  DetectorHarness h;
  h.p.set("colour.connected", 0);
  ColourDetector clarke;
  const Evidence e1 = h.run(clarke, img);
  EXPECT_GT(obstacleFraction(e1.map, shadow), 0.99);

  h.p.set("colour.brightness_weight", 0.25);
  ColourDetector tolerant;
  const Evidence e = h.run(tolerant, img);
  EXPECT_LT(obstacleFraction(e.map, shadow), 0.01);
  EXPECT_GT(obstacleFraction(e.map, black), 0.99);
  EXPECT_GT(obstacleFraction(e.map, red), 0.99);
  EXPECT_LT(obstacleFraction(e.map, {120, 120, 200, 80}), 0.01);  // the lit floor
}

TEST(ColourSafeRegion, defaultTrapezoid_leavesOutADoorAndACabinetBesideTheRobot_thatTheBandLearns) {
  // SUN's corridor: a door and a cabinet stand in the band's lower corners
  // (the outer 20 % of its width on each side), a dark patterned carpet between.
  cv::Mat img = floorImage(320, 240, {60, 64, 72}, 8.0, 26);
  const cv::Rect door(0, 0, 64, 240), cabinet(256, 0, 64, 240);
  img(door).setTo(cv::Scalar(40, 90, 150));
  img(cabinet).setTo(cv::Scalar(105, 105, 100));
  const cv::Rect farFloor(100, 100, 120, 80), doorAbove(5, 100, 50, 80), cabinetAbove(262, 100, 50, 80);
  DetectorHarness h;
  h.p.set("colour.connected", 0);
  h.p.set("colour.wall_lines", 0);
  ColourDetector trapezoid;
  const Evidence e = h.run(trapezoid, img);
  EXPECT_LT(obstacleFraction(e.map, farFloor), 0.02);
  EXPECT_GT(obstacleFraction(e.map, doorAbove), 0.98);
  EXPECT_GT(obstacleFraction(e.map, cabinetAbove), 0.98);

  const double carpetRed = 72 / 255.0;
  EXPECT_LT(std::abs(e.diagnostics.at("mean2") - carpetRed), 0.025);

  h.p.set("colour.region", 0);  // the whole band: the door and the cabinet are 40 % of it
  ColourDetector band;
  const Evidence b = h.run(band, img);
  EXPECT_GT(std::abs(b.diagnostics.at("mean2") - carpetRed), 0.06);  // the model is part door, part cabinet
}
