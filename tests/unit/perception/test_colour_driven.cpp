// colour.driven_over_m: a second floor colour (tile grout) that the safe region
// keeps holding while the robot drives forward joins the floor model, in thin
// lines only. Found in closed loop: on a tiled floor with dark grout the robot
// braked for every grout line near its front and crawled at 0.05 m/s.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "scene.hpp"
#include "sightline/perception/detectors.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

const cv::Scalar kTile{165, 170, 175}, kGrout{85, 90, 95};

// Light tiles with 3-pixel dark grout lines (through the safe region too) and
// a wide box of the grout's colour standing further up.
cv::Mat tiledFloor(int seed, bool box) {
  cv::Mat img = floorImage(320, 240, kTile, 2.0, seed);
  for (int u : {40, 100, 160, 220, 280}) img.colRange(u, u + 3).rowRange(130, 240).setTo(kGrout);
  for (int v : {170, 215}) img.rowRange(v, v + 3).setTo(kGrout);
  if (box) img(cv::Rect(110, 135, 90, 25)).setTo(kGrout);
  return img;
}

struct Drive : DetectorHarness {
  ColourDetector d;
  Evidence step(const cv::Mat& img, std::optional<Pose2D> pose) { return DetectorHarness::run(d, img, false, pose); }
  // Frames while the odometry advances `step_m` per frame.
  Evidence run(int frames, double step_m, bool box) {
    Evidence e;
    for (int i = 0; i < frames; ++i) e = step(tiledFloor(i + 1, box), Pose2D{i * step_m, 0.0, 0.0});
    return e;
  }
};

const cv::Rect kGroutLine{221, 180, 1, 30};  // inside the column of grout at u = 220..222, between the row lines
const cv::Rect kBoxInside{120, 140, 70, 15};

}  // namespace

TEST(ColourDrivenOver, groutDrivenOverForHalfAMetre_isFloor_aWideBoxOfItsColourIsNot) {
  Drive s;
  s.p.set("colour.wall_lines", 0);  // the box's straight top edge is not under test here
  const Evidence first = s.step(tiledFloor(1, true), Pose2D{0, 0, 0});
  ASSERT_GT(obstacleFraction(first.map, kGroutLine), 0.9) << "Clarke's one-colour model calls grout obstacle";
  const Evidence e = s.run(40, 0.02, true);  // 0.8 m forward
  EXPECT_EQ(e.diagnostics.at("driven_over_colours"), 1.0);
  EXPECT_LT(obstacleFraction(e.map, kGroutLine), 0.1) << "the grout it drove over";
  EXPECT_GT(obstacleFraction(e.map, kBoxInside), 0.9) << "a box of the grout's colour is too wide to be grout";
}

TEST(ColourDrivenOver, standingStill_orTurningOnTheSpot_learnsNothing) {
  Drive s;
  Evidence e;
  for (int i = 0; i < 60; ++i) e = s.step(tiledFloor(i + 1, false), Pose2D{0, 0, 0.05 * i});
  EXPECT_EQ(e.diagnostics.at("driven_over_colours"), 0.0);
  EXPECT_GT(obstacleFraction(e.map, kGroutLine), 0.9);
}

TEST(ColourDrivenOver, tooShortADrive_orOff_orNoOdometry_keepsClarkesOneColour) {
  struct Case {
    double driveM;
    int frames;
    bool odometry;
  };
  for (const Case c : {Case{0.5, 20, true}, Case{0.0, 40, true}, Case{0.5, 40, false}}) {
    Drive s;
    s.p.set("colour.driven_over_m", c.driveM);
    Evidence e;
    for (int i = 0; i < c.frames; ++i)
      e = s.step(tiledFloor(i + 1, false), c.odometry ? std::optional<Pose2D>(Pose2D{0.02 * i, 0, 0}) : std::nullopt);
    EXPECT_GT(obstacleFraction(e.map, kGroutLine), 0.9) << c.driveM << " " << c.frames << " " << c.odometry;
  }
}

TEST(ColourDrivenOver, resetForgetsTheColoursDrivenOver) {
  Drive s;
  s.run(40, 0.02, false);
  s.d.reset();
  const Evidence e = s.step(tiledFloor(50, false), Pose2D{1.0, 0, 0});
  EXPECT_EQ(e.diagnostics.at("driven_over_colours"), 0.0);
  EXPECT_GT(obstacleFraction(e.map, kGroutLine), 0.9);
}
