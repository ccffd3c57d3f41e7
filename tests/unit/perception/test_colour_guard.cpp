// The colour model over a sequence: what it adapts toward while an obstacle
// covers part of the safe region (colour.adapt_floor_only), and how a model
// kept by the guard is let go after a large turn (colour.guard_release_deg).
// Found in closed loop: spinning beside a box, the model took in the box, then
// called the tiles obstacle and kept itself for minutes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "scene.hpp"
#include "sightline/perception/detectors.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

const cv::Scalar kFloor{150, 160, 170}, kBox{40, 70, 110};

// Runs a detector frame by frame with an odometry pose per frame.
struct Sequence : DetectorHarness {
  ColourDetector d;
  Evidence step(const cv::Mat& img, std::optional<Pose2D> pose) { return DetectorHarness::run(d, img, false, pose); }
  cv::Rect regionBox() { return cv::boundingRect(ColourDetector::safeRegion({320, 240}, p.values, &floorVisible)); }
};

Pose2D turnedBy(double deg) { return {0.0, 0.0, deg * M_PI / 180.0}; }

// The floor with a box over the left `share` of the safe region's columns.
cv::Mat boxOverRegion(const cv::Rect& region, double share, int seed) {
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, seed);
  const int w = std::min(320 - region.x, static_cast<int>(region.width * share));
  img(cv::Rect(0, region.y - 30, region.x + w, 240 - region.y + 30)).setTo(kBox);
  return img;
}

}  // namespace

TEST(ColourAdaptation, boxCoveringAThirdOfTheRegion_isNotBlendedIntoTheFloorModel) {
  // {adapt toward floor-like pixels only, guard fraction}: below Clarke's guard of a
  // half, his mean over the whole region moves toward the box; the floor-only
  // adaptation or the default guard of a quarter (the model kept) do not.
  struct Case {
    int floorOnly;
    double guard;
    bool blended;
  };
  for (const Case c : {Case{1, 0.5, false}, Case{0, 0.5, true}, Case{0, -1, false}}) {
    Sequence s;
    s.p.set("colour.adapt_floor_only", c.floorOnly);
    s.p.set("colour.robust_learning", 0);
    if (c.guard > 0) s.p.set("colour.guard_fraction", c.guard);
    const cv::Rect region = s.regionBox();
    s.step(floorImage(320, 240, kFloor, 2.0, 1), turnedBy(0));
    Evidence e;
    for (int i = 0; i < 30; ++i) e = s.step(boxOverRegion(region, 0.35, 2 + i), turnedBy(i));
    const double covered = e.diagnostics.at("region_obstacle_fraction");
    ASSERT_GT(covered, 0.25);
    ASSERT_LT(covered, 0.5);
    const double red = e.diagnostics.at("mean2") * 255;  // the floor's R is 170, the box's 110
    const Evidence after = s.step(floorImage(320, 240, kFloor, 2.0, 40), turnedBy(30));
    const double floorCalledObstacle = obstacleFraction(after.map, cv::Rect(0, 150, 320, 80));
    if (!c.blended) {
      EXPECT_NEAR(red, 170, 3) << c.floorOnly << " " << c.guard;
      EXPECT_LT(floorCalledObstacle, 0.02) << c.floorOnly << " " << c.guard;
    } else {
      EXPECT_LT(red, 160);
    }
  }
}

TEST(ColourGuard, modelKeptThroughAQuarterTurn_isLearnedAfresh) {
  // The model learned on a dark floor; then every frame shows a floor 70 levels
  // brighter (the lights came on): the whole region looks like obstacle, so the
  // guard keeps the old model frame after frame.
  const cv::Scalar dark{80, 90, 100}, lit{150, 160, 170};
  for (const double release : {90.0, 0.0}) {
    Sequence s;
    s.p.set("colour.guard_release_deg", release);
    s.step(floorImage(320, 240, dark, 2.0, 1), turnedBy(0));
    int keptFrames = 0, releasedAt = -1;
    Evidence e;
    for (int i = 1; i <= 40; ++i) {
      e = s.step(floorImage(320, 240, lit, 2.0, 1 + i), turnedBy(5.0 * i));  // turning 5 deg per frame
      if (e.diagnostics.at("model_kept") > 0) ++keptFrames;
      if (releasedAt < 0 && e.diagnostics.count("model_released")) releasedAt = i;
    }
    if (release > 0) {
      // Released once the turn while kept passed 90 deg (frame 19: 18 steps of 5 deg after the first kept frame).
      EXPECT_GE(releasedAt, 18);
      EXPECT_LE(releasedAt, 20);
      EXPECT_LT(obstacleFraction(e.map, cv::Rect(0, 150, 320, 80)), 0.02);  // the lit floor is floor
      EXPECT_NEAR(e.diagnostics.at("mean2") * 255, 170, 3);
    } else {  // Clarke: kept for as long as the region looks like obstacle
      EXPECT_EQ(releasedAt, -1);
      EXPECT_EQ(keptFrames, 40);
      EXPECT_GT(obstacleFraction(e.map, cv::Rect(0, 150, 320, 80)), 0.9);
    }
  }
}

TEST(ColourGuard, byDefault_aWallFillingTheRegionThroughHalfATurn_isNotLearnedAsFloor) {
  // The doorways run (issue 10): turning on the spot between a box and a wall,
  // one of them filled the safe region for well over 90 deg of the turn; the
  // quarter-turn release learned the wall as floor and the robot drove into it.
  // The default releases only after a full turn kept.
  Sequence s;
  const cv::Rect region = s.regionBox();
  s.step(floorImage(320, 240, kFloor, 2.0, 1), turnedBy(0));
  Evidence e;
  for (int i = 1; i <= 36; ++i) {  // 180 deg, 5 deg a frame
    e = s.step(boxOverRegion(region, 1.2, 1 + i), turnedBy(5.0 * i));
    ASSERT_EQ(e.diagnostics.count("model_released"), 0u) << "released at " << 5 * i << " deg";
  }
  EXPECT_GT(e.diagnostics.at("model_kept"), 0);
  EXPECT_GT(obstacleFraction(e.map, region), 0.9);  // the wall is still obstacle
  EXPECT_NEAR(e.diagnostics.at("mean2") * 255, 170, 3);  // the model is the floor's
}

TEST(ColourGuard, withoutOdometry_theKeptModelStays) {
  Sequence s;
  s.step(floorImage(320, 240, {80, 90, 100}, 2.0, 1), std::nullopt);
  Evidence e;
  for (int i = 1; i <= 40; ++i) e = s.step(floorImage(320, 240, {150, 160, 170}, 2.0, 1 + i), std::nullopt);
  EXPECT_EQ(e.diagnostics.count("model_released"), 0u);
  EXPECT_GT(e.diagnostics.at("model_kept"), 0);
}

TEST(ColourGuard, anObstacleAheadWhileTheRobotStandsStill_keepsTheModel) {
  // A box filling the region in front of a robot that does not move: the guard holds (Clarke).
  Sequence s;
  const cv::Rect region = s.regionBox();
  s.step(floorImage(320, 240, kFloor, 2.0, 1), turnedBy(0));
  Evidence e;
  for (int i = 0; i < 60; ++i) e = s.step(boxOverRegion(region, 1.2, 2 + i), turnedBy(0.2 * i));  // 12 deg of jitter
  EXPECT_EQ(e.diagnostics.count("model_released"), 0u);
  EXPECT_GT(e.diagnostics.at("model_kept"), 0);
  EXPECT_NEAR(e.diagnostics.at("mean2") * 255, 170, 3);
}

TEST(ColourDim, darkMagentaBoxOnADarkGreyFloor_isObstacle_andTheFloorStaysFloor) {
  // The same scene in normal light and at a third of it: every colour difference
  // shrinks with the light, eq. 5.1's fixed threshold does not.
  const cv::Scalar floorLit{120, 126, 132}, boxLit{150, 60, 170};
  for (const double light : {1.0, 1.0 / 3}) {
    for (const double dimRef : {0.35, 0.0}) {
      Sequence s;
      s.p.set("colour.dim_reference", dimRef);
      const cv::Scalar floor = floorLit * light, box = boxLit * light;
      cv::Mat img = floorImage(320, 240, floor, 1.5, 3);
      const cv::Rect boxRect(120, 60, 80, 60);
      img(boxRect).setTo(box);
      s.step(floorImage(320, 240, floor, 1.5, 2), std::nullopt);  // the model, learned on the floor
      const Evidence e = s.step(img, std::nullopt);
      const double boxObstacle = obstacleFraction(e.map, boxRect);
      const double floorObstacle = obstacleFraction(e.map, cv::Rect(0, 150, 320, 80));
      EXPECT_LT(floorObstacle, 0.02) << "light " << light << ", dim_reference " << dimRef;
      if (light == 1.0 || dimRef > 0) {
        EXPECT_GT(boxObstacle, 0.95) << "light " << light << ", dim_reference " << dimRef;
      } else {  // Clarke's fixed threshold in the dark: the box is floor
        EXPECT_LT(boxObstacle, 0.5);
      }
    }
  }
}

namespace {

Pose2D drivenTo(double x_m, double deg = 0.0) { return {x_m, 0.0, deg * M_PI / 180.0}; }

// Drives 0.6 m over the plain floor (the model is confirmed), then creeps up to
// a dark object whose shade spreads over the region a little more every frame,
// stops there and turns on the spot: the lit floor again.
struct DriftThenTurn {
  Evidence drifted, turned;
};
DriftThenTurn driftThenTurn(Sequence& s) {
  for (int i = 0; i <= 20; ++i) s.step(floorImage(320, 240, kFloor, 2.0, 1 + i), drivenTo(0.03 * i));
  DriftThenTurn r;
  for (int i = 1; i <= 30; ++i) {  // 2 levels darker a frame, 1 cm a frame, then still
    const double k = 1.0 - 0.013 * i;
    const cv::Scalar shade{kFloor[0] * k, kFloor[1] * k, kFloor[2] * k};
    r.drifted = s.step(floorImage(320, 240, shade, 2.0, 30 + i), drivenTo(0.6 + 0.01 * std::min(i, 10)));
  }
  for (int i = 1; i <= 10; ++i) r.turned = s.step(floorImage(320, 240, kFloor, 2.0, 70 + i), drivenTo(0.7, 8.0 * i));
  return r;
}

}  // namespace

TEST(ColourConfirmed, aModelThatDriftedIntoShade_givesWayToTheOneConfirmedByDrivingOverTheFloor) {
  // The walker run (issue 10): creeping up to a dark cylinder, the model adapted
  // to its shade a little every frame (never a quarter of the region obstacle),
  // until the lit tiles were obstacle all round; the guard kept that model and
  // the robot turned on the spot for minutes. The model it had driven over the
  // floor with comes back; with colour.confirm_m = 0 (Clarke) the drift stays.
  for (const double confirm : {0.4, 0.0}) {
    Sequence s;
    s.p.set("colour.confirm_m", confirm);
    const DriftThenTurn r = driftThenTurn(s);
    ASSERT_LT(r.drifted.diagnostics.at("mean2") * 255, 150) << "the model did not drift: no test";
    const double litCalledObstacle = obstacleFraction(r.turned.map, cv::Rect(0, 150, 320, 80));
    if (confirm > 0) {
      EXPECT_LT(litCalledObstacle, 0.02);
      EXPECT_NEAR(r.turned.diagnostics.at("mean2") * 255, 170, 4);
    } else {
      EXPECT_GT(litCalledObstacle, 0.9);
      EXPECT_GT(r.turned.diagnostics.at("model_kept"), 0);
    }
  }
}

TEST(ColourConfirmed, aBoxFillingTheRegionAfterTheDrive_staysObstacle) {
  // The confirmed model calls the box obstacle too: nothing to restore.
  Sequence s;
  const cv::Rect region = s.regionBox();
  for (int i = 0; i <= 20; ++i) s.step(floorImage(320, 240, kFloor, 2.0, 1 + i), drivenTo(0.03 * i));
  Evidence e;
  for (int i = 1; i <= 36; ++i) {
    e = s.step(boxOverRegion(region, 1.2, 30 + i), drivenTo(0.6, 5.0 * i));
    ASSERT_EQ(e.diagnostics.count("model_restored"), 0u) << "frame " << i;
  }
  EXPECT_EQ(e.diagnostics.at("confirmed"), 1);
  EXPECT_GT(obstacleFraction(e.map, region), 0.9);
}

TEST(ColourConfirmed, turningOnTheSpot_confirmsNothing) {
  // The region swept by a turn is not driven over: no model is confirmed.
  Sequence s;
  Evidence e;
  for (int i = 0; i <= 40; ++i) e = s.step(floorImage(320, 240, kFloor, 2.0, 1 + i), turnedBy(9.0 * i));
  EXPECT_EQ(e.diagnostics.at("confirmed"), 0);
  // ... nor driving 0.6 m backwards.
  Sequence b;
  for (int i = 0; i <= 20; ++i) e = b.step(floorImage(320, 240, kFloor, 2.0, 1 + i), drivenTo(-0.03 * i));
  EXPECT_EQ(e.diagnostics.at("confirmed"), 0);
}
