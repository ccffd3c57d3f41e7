// The colour detector's single-frame robustness (issue 8): the floor is one
// surface that reaches the safe region (colour.connected), and the model can be
// learned from the safe region's floor-like majority (colour.robust_learning).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "scene.hpp"
#include "sightline/perception/detectors.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

struct ColourCase {
  PerceptionParams p;
  AnalyticGroundModel ground{testCamera()};
  cv::Mat1b gray, floorVisible;
  Frame frame;
  ColourCase() {
    floorVisible.create(ground.height(), ground.width());
    for (int v = 0; v < ground.height(); ++v)
      for (int u = 0; u < ground.width(); ++u) floorVisible(v, u) = ground.seesFloor(u, v) ? 255 : 0;
  }
  Evidence detect(const cv::Mat& img) {
    ColourDetector d;  // a fresh detector: a single frame, learned from its own safe region
    frame.image = img;
    cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
    DetectorInput in;
    in.frame = &frame;
    in.gray = &gray;
    in.ground = &ground;
    in.floorVisible = &floorVisible;
    in.params = &p.values;
    Evidence e;
    d.detect(in, e);
    return e;
  }
};

double obstacleShare(const cv::Mat1f& e, const cv::Rect& r) {
  return static_cast<double>(cv::countNonZero(e(r) >= 0.5f)) / r.area();
}

const cv::Scalar kFloor{150, 160, 170};

// A wall of the floor's own colour in the upper 100 rows, standing on a dark
// skirting board (rows 100-117) that runs across the whole view.
cv::Mat wallOnSkirting() {
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 3);
  img.rowRange(100, 118).setTo(cv::Scalar(50, 50, 55));
  return img;
}

}  // namespace

TEST(ColourConnectedFloor, floorColouredWallBeyondASkirtingBoard_isObstacle) {
  ColourCase t;
  const cv::Rect wall(0, 10, 320, 80), nearFloor(0, 140, 320, 60);
  t.p.set("colour.connected", 1);
  const Evidence on = t.detect(wallOnSkirting());
  EXPECT_GT(obstacleShare(on.map, wall), 0.95);
  EXPECT_LT(obstacleShare(on.map, nearFloor), 0.02);
  EXPECT_GT(on.diagnostics.at("unconnected_floor_px"), 0.9 * wall.area());
  // Clarke's colour model alone calls the wall floor: it has the floor's colour.
  t.p.set("colour.connected", 0);
  EXPECT_LT(obstacleShare(t.detect(wallOnSkirting()).map, wall), 0.05);
}

TEST(ColourConnectedFloor, thinGroutLinesAcrossTheFloor_doNotCutTheFarFloorOff) {
  ColourCase t;
  t.p.set("colour.connected", 1);
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 4);
  for (int v = 30; v < 200; v += 40) img.rowRange(v, v + 2).setTo(cv::Scalar(60, 60, 60));  // lateral grout, 2 px
  const Evidence e = t.detect(img);
  EXPECT_LT(obstacleShare(e.map, cv::Rect(0, 5, 320, 20)), 0.02);  // the floor beyond every grout line
  EXPECT_LT(obstacleShare(e.map, cv::Rect(0, 120, 320, 30)), 0.02);
}

TEST(ColourConnectedFloor, floorAroundAnObstacle_staysFloor) {
  ColourCase t;
  t.p.set("colour.connected", 1);
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 5);
  cv::rectangle(img, cv::Rect(100, 60, 120, 80), cv::Scalar(200, 40, 40), cv::FILLED);
  const Evidence e = t.detect(img);
  EXPECT_LT(obstacleShare(e.map, cv::Rect(130, 10, 60, 40)), 0.02);  // behind the box, reached round its sides
  EXPECT_GT(obstacleShare(e.map, cv::Rect(110, 70, 100, 60)), 0.98);
}

TEST(ColourRobustLearning, wallCoveringAThirdOfTheSafeRegion_doesNotShiftTheModel) {
  // A saturated wall fills the left third of the view (and of the safe band);
  // the floor is the band's majority.
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 6);
  img.colRange(0, 100).setTo(cv::Scalar(10, 250, 250));
  const cv::Rect floor(140, 20, 180, 200), wall(0, 20, 90, 200);
  ColourCase t;
  t.p.set("colour.connected", 0);
  t.p.set("colour.robust_learning", 1);
  const Evidence robust = t.detect(img);
  EXPECT_LT(obstacleShare(robust.map, floor), 0.02);
  EXPECT_GT(obstacleShare(robust.map, wall), 0.98);
  EXPECT_NEAR(robust.diagnostics.at("mean1"), kFloor[1] / 255.0, 0.02);
  // Clarke's mean over the whole band lies between wall and floor.
  t.p.set("colour.robust_learning", 0);
  const Evidence plain = t.detect(img);
  EXPECT_GT(std::abs(plain.diagnostics.at("mean1") - kFloor[1] / 255.0), 0.1);
}
