// The colour floor model learned offline (learn-floor), used as a prior, and
// the multi-modal (k-means) extension of Clarke's single model (seed 003 ch. 5).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "scene.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/perception/segmenter.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

using ColourRun = DetectorHarness;

// Floor of colour `floorBgr` in the lower half, something else (a wall) above.
cv::Mat floorBelowWall(cv::Scalar floorBgr, int seed) {
  cv::Mat img = floorImage(320, 240, floorBgr, 3.0, seed);
  img.rowRange(0, 120).setTo(cv::Scalar(200, 60, 40));
  return img;
}

// A two-tone floor: vertical tiles of `tile` colour 24 px wide, with `grout`
// lines 8 px wide (25 % of the pixels), plus noise.
cv::Mat twoToneFloor(cv::Scalar tile, cv::Scalar grout, int seed) {
  cv::Mat img = floorImage(320, 240, tile, 2.0, seed);
  cv::Mat g = floorImage(320, 240, grout, 2.0, seed + 100);
  for (int u = 24; u < 320; u += 32) g.colRange(u, std::min(u + 8, 320)).copyTo(img.colRange(u, std::min(u + 8, 320)));
  return img;
}

}  // namespace

TEST(ColourFloorModel, learnFromImages_recoversTheFloorMeanInTheRegionOnly) {
  std::vector<cv::Mat> set;
  for (int i = 0; i < 4; ++i) set.push_back(floorBelowWall({60, 120, 180}, i + 1));
  cv::Mat1b lowerHalf(240, 320, uchar(0));
  lowerHalf.rowRange(120, 240).setTo(255);
  ColourFloorModel m;
  ASSERT_EQ(m.learnFromImages(set, lowerHalf, ColourFloorModel::Space::RGB), "");
  EXPECT_NEAR(m.mean[0], 60 / 255.0, 0.003);
  EXPECT_NEAR(m.mean[1], 120 / 255.0, 0.003);
  EXPECT_NEAR(m.mean[2], 180 / 255.0, 0.003);
  EXPECT_NEAR(std::sqrt(m.variance[1]) * 255, 3.0, 0.5);  // the noise sigma
  // The per-pixel model outside the region is the single model, not the wall.
  const cv::Vec3f top = m.meanMap.at<cv::Vec3f>(10, 10);
  EXPECT_NEAR(top[2], m.mean[2], 1e-6);
  EXPECT_EQ(m.learned(10, 10), 0);
  EXPECT_EQ(m.learned(200, 10), 255);
}

TEST(ColourFloorModel, learnFromImages_refusesBadSets) {
  ColourFloorModel m;
  const auto rgb = ColourFloorModel::Space::RGB;
  EXPECT_NE(m.learnFromImages({floorImage(32, 24), floorImage(40, 24)}, {}, rgb).find("size"), std::string::npos);
  cv::Mat grey(24, 32, CV_8UC1, cv::Scalar(100));
  EXPECT_NE(m.learnFromImages({grey}, {}, rgb).find("colour"), std::string::npos);
  EXPECT_NE(m.learnFromImages({floorImage(32, 24)}, cv::Mat1b(24, 32, uchar(0)), rgb).find("empty"),
            std::string::npos);
  EXPECT_NE(m.learnFromImages({floorImage(32, 24)}, {}, rgb, 7).find("modes"), std::string::npos);
  EXPECT_FALSE(m.valid);
}

TEST(ColourDetector, priorModel_wallFillingTheSafeRegionAtTheFirstFrame_isObstacle) {
  // Wall-close: from the first frame on, the lower 60 % of the image (all of
  // the safe region) is a wall whose colour is not the floor's.
  cv::Mat wall = floorImage(320, 240, {110, 160, 150}, 3.0, 7);
  floorImage(320, 240, {60, 120, 180}, 3.0, 8).rowRange(0, 96).copyTo(wall.rowRange(0, 96));
  const cv::Rect band(0, 204, 320, 36);

  ColourRun t;  // default adaptation rate and guard
  ColourDetector plain;
  EXPECT_LT(obstacleFraction(t.run(plain, wall).map, band), 0.01);  // it learns the wall as floor

  std::vector<cv::Mat> set;
  for (int i = 0; i < 3; ++i) set.push_back(floorImage(320, 240, {60, 120, 180}, 3.0, 20 + i));
  ColourFloorModel prior;
  ASSERT_EQ(prior.learnFromImages(set, {}, ColourFloorModel::Space::RGB), "");
  ColourDetector withPrior;
  withPrior.setModel(prior);
  for (int frame = 0; frame < 5; ++frame) {
    const Evidence e = t.run(withPrior, wall);
    EXPECT_GT(obstacleFraction(e.map, band), 0.99) << "frame " << frame;
    EXPECT_EQ(e.diagnostics.at("model_kept"), 1);
    EXPECT_LT(obstacleFraction(e.map, {0, 0, 320, 90}), 0.01);  // the floor beyond is floor
  }
  EXPECT_NEAR(withPrior.model().mean[2], prior.mean[2], 1e-6);
}

TEST(ObstacleSegmenter, floorModel_survivesTheFirstFrameAndReset) {
  PerceptionParams p;
  for (const char* k : {"edge.enabled", "temporal.enabled", "histogram.enabled", "li.enabled"})
    if (p.table.find(k)) p.set(k, 0);
  p.set("fusion.w_colour", 1.0);
  const AnalyticGroundModel ground(testCamera());
  cv::Mat wall = floorImage(320, 240, {110, 160, 150}, 3.0, 7);
  std::vector<cv::Mat> set{floorImage(320, 240, {60, 120, 180}, 3.0, 1)};
  ColourFloorModel prior;
  ASSERT_EQ(prior.learnFromImages(set, {}, ColourFloorModel::Space::RGB), "");
  ObstacleSegmenter seg;
  seg.setFloorModel(prior);
  Frame f;
  f.image = wall;
  SegmentationResult r;
  for (int i = 0; i < 2; ++i) {
    seg.process(f, ground, p.values, r);
    EXPECT_GT(cv::countNonZero(r.obstacleMask.rowRange(204, 240)), 0.99 * 320 * 36) << "pass " << i;
    seg.reset();
  }
}

TEST(ColourDetector, twoModes_callBothColoursOfATwoToneFloorFloor_andAThirdColourObstacle) {
  const cv::Scalar tile(150, 160, 170), grout(70, 75, 80), block(40, 60, 190);
  cv::Mat img = twoToneFloor(tile, grout, 3);
  const cv::Rect obstacle(120, 40, 80, 60);
  cv::rectangle(img, obstacle, block, cv::FILLED);
  cv::Mat1b floor(img.size(), 255);
  floor(obstacle).setTo(0);
  const cv::Rect groutLine(56, 110, 8, 60), tileArea(32, 110, 24, 60);

  ColourRun t;
  t.p.set("colour.modes", 2);
  ColourDetector two;
  const Evidence e2 = t.run(two, img);
  EXPECT_EQ(e2.diagnostics.at("modes"), 2);
  EXPECT_LT(obstacleFraction(e2.map, groutLine), 0.01);
  EXPECT_LT(obstacleFraction(e2.map, tileArea), 0.01);
  EXPECT_GT(obstacleFraction(e2.map, obstacle), 0.99);
  ASSERT_EQ(two.model().modes.size(), 2u);
  EXPECT_NEAR(two.model().modes[0].weight, 0.75, 0.05);  // tiles, then grout

  t.p.set("colour.modes", 1);  // Clarke's single model calls the grout obstacle
  ColourDetector one;
  const Evidence e1 = t.run(one, img);
  EXPECT_GT(obstacleFraction(e1.map, groutLine), 0.9);
  EXPECT_GT(obstacleFraction(e1.map, obstacle), 0.99);
}

TEST(ColourDetector, twoModes_followSlowLightingChangeOfBothColours) {
  ColourRun t;
  t.p.set("colour.modes", 2);
  t.p.set("colour.adapt_rate", 0.5);
  ColourDetector d;
  Evidence e;
  for (int i = 0; i <= 10; ++i) {
    const double f = 1.0 - 0.02 * i;  // 20 % darker over ten frames
    e = t.run(d, twoToneFloor(cv::Scalar(150, 160, 170) * f, cv::Scalar(70, 75, 80) * f, i));
  }
  EXPECT_LT(obstacleFraction(e.map, {0, 100, 320, 140}), 0.01);
  ASSERT_EQ(d.model().modes.size(), 2u);
  EXPECT_NEAR(d.model().modes[0].mean[0] * 255, 150 * 0.8, 4.0);
}

TEST(ColourFloorModel, rareColour_belowMinimumWeight_isNoMode) {
  cv::Mat img = floorImage(320, 240, {100, 110, 120}, 2.0, 5);
  for (int u = 0; u < 320; u += 50) img.colRange(u, u + 1).setTo(cv::Scalar(20, 20, 20));  // 2 % specks
  ColourFloorModel m;
  ASSERT_EQ(m.learnFromImages({img}, {}, ColourFloorModel::Space::RGB, 2, 0.05), "");
  ASSERT_EQ(m.modes.size(), 1u);
  EXPECT_NEAR(m.modes[0].mean[0], 100 / 255.0, 0.01);
  ASSERT_EQ(m.learnFromImages({img}, {}, ColourFloorModel::Space::RGB, 2, 0.01), "");
  EXPECT_EQ(m.modes.size(), 2u);
}

TEST(ColourFloorModel, modes_saveThenLoad_roundTrip_andHsHueWrapsRound) {
  // HS: a red floor whose hue straddles 0/180 and a blue grout.
  cv::Mat img(60, 80, CV_8UC3);
  for (int u = 0; u < 80; ++u) img.col(u).setTo(u % 4 == 3 ? cv::Scalar(200, 60, 40) : u % 2 ? cv::Scalar(40, 30, 200) : cv::Scalar(30, 40, 200));
  ColourFloorModel m;
  ASSERT_EQ(m.learnFromImages({img}, {}, ColourFloorModel::Space::HS, 2), "");
  ASSERT_EQ(m.modes.size(), 2u);
  const float h = m.modes[0].mean[0];
  EXPECT_TRUE(h < 0.03f || h > 0.97f) << h;  // red, not the average of 0.01 and 0.99
  const std::string path = ::testing::TempDir() + "floor_modes.yml";
  ASSERT_EQ(m.save(path), "");
  ColourFloorModel back;
  ASSERT_EQ(back.load(path), "");
  EXPECT_EQ(back.modesK, 2);
  ASSERT_EQ(back.modes.size(), 2u);
  EXPECT_NEAR(back.modes[1].mean[0], m.modes[1].mean[0], 1e-6);
  EXPECT_NEAR(back.modes[1].weight, m.modes[1].weight, 1e-6);
}
