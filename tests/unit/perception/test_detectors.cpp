#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "scene.hpp"
#include "sightline/perception/detectors.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

using DetectorRun = DetectorHarness;

double meanIn(const cv::Mat1f& m, const cv::Rect& r) { return cv::mean(m(r))[0]; }

}  // namespace

TEST(ColourDetector, redBlockOnGreyFloor_blockIsObstacleFloorIsNot) {
  DetectorRun t;
  cv::Mat img = floorImage();
  const cv::Rect block(120, 60, 80, 70);
  cv::rectangle(img, block, cv::Scalar(30, 30, 200), cv::FILLED);
  ColourDetector d;
  const Evidence e = t.run(d, img);
  ASSERT_EQ(e.map.size(), img.size());
  EXPECT_GT(cv::countNonZero(e.map(block) >= 0.5f), 0.99 * block.area());
  cv::Mat1b floor(img.size(), 255);
  floor(block).setTo(0);
  EXPECT_EQ(cv::countNonZero((e.map >= 0.5f) & floor), 0);
  EXPECT_EQ(e.diagnostics.at("model_valid"), 1);
}

TEST(ColourDetector, differenceAtThreshold_givesHalfEvidence) {
  // Uniform floor (variance 0): D = 3 (26/255)^2 = 0.0312 just above the
  // default threshold 0.03 -> the ramp gives (0.0312 - 0.015) / 0.03 = 0.54.
  DetectorRun t;
  cv::Mat img = floorImage(320, 240, {100, 100, 100}, 0.0);
  const cv::Rect block(100, 40, 60, 40);
  cv::rectangle(img, block, cv::Scalar(126, 126, 126), cv::FILLED);
  ColourDetector d;
  const Evidence e = t.run(d, img);
  EXPECT_NEAR(meanIn(e.map, block), 0.54, 0.01);
  EXPECT_NEAR(meanIn(e.map, {0, 200, 320, 40}), 0.0, 1e-6);
  // A hard threshold (ramp 0) turns the same pixels fully to obstacle.
  t.p.set("colour.ramp", 0.0);
  ColourDetector hard;
  EXPECT_NEAR(meanIn(t.run(hard, img).map, block), 1.0, 1e-6);
}

TEST(ColourDetector, obstacleFillingSafeRegion_keepsOldModel) {
  DetectorRun t;
  t.p.set("colour.adapt_rate", 1.0);
  ColourDetector d;
  t.run(d, floorImage());
  const cv::Vec3f learned = d.model().mean;
  // A wall close enough to fill the whole bottom band.
  cv::Mat wall = floorImage();
  cv::rectangle(wall, cv::Rect(0, 120, 320, 120), cv::Scalar(20, 200, 20), cv::FILLED);
  const Evidence e = t.run(d, wall);
  EXPECT_EQ(e.diagnostics.at("model_kept"), 1);
  EXPECT_NEAR(d.model().mean[1], learned[1], 1e-6);
  EXPECT_GT(meanIn(e.map, {0, 200, 320, 40}), 0.99);  // and the wall stays an obstacle
  // With the guard off, the wall teaches the model.
  t.p.set("colour.guard_fraction", 1.0);
  t.run(d, wall);
  EXPECT_GT(d.model().mean[1], learned[1] + 0.2);
}

TEST(ColourDetector, slowLightingChange_isFollowed) {
  DetectorRun t;
  t.p.set("colour.adapt_rate", 0.5);
  ColourDetector d;
  Evidence e;
  for (int i = 0; i <= 10; ++i) e = t.run(d, floorImage(320, 240, cv::Scalar::all(100 + 4 * i), 1.0, i));
  // 40 grey levels brighter than at the start (D = 0.074 > t): still floor.
  EXPECT_LT(meanIn(e.map, {0, 0, 320, 240}), 0.05);
  EXPECT_NEAR(d.model().mean[0], 140 / 255.0, 0.03);
}

TEST(ColourDetector, hsSpace_ignoresShadowsButIsBlindToGreyOnGrey) {
  // Clarke ch. 5.2: HS is immune to lighting, and blind to grey/black obstacles.
  DetectorRun t;
  t.p.set("colour.space", 1);
  cv::Mat img = floorImage(320, 240, {60, 110, 160}, 1.0);  // an orange-brown floor
  const cv::Rect shadow(0, 60, 100, 60), blue(120, 60, 60, 60), black(220, 60, 60, 60);
  img(shadow) *= 0.5;                                     // same hue and saturation, darker
  cv::rectangle(img, blue, cv::Scalar(200, 60, 30), cv::FILLED);
  cv::rectangle(img, black, cv::Scalar(10, 10, 10), cv::FILLED);
  ColourDetector d;
  const Evidence e = t.run(d, img);
  EXPECT_LT(meanIn(e.map, shadow), 0.1);
  EXPECT_GT(meanIn(e.map, blue), 0.9);
  // RGB on the same frame sees the shadow (and the black block) as obstacle.
  t.p.set("colour.space", 0);
  ColourDetector rgb;
  const Evidence er = t.run(rgb, img);
  EXPECT_GT(meanIn(er.map, shadow), 0.9);
  EXPECT_GT(meanIn(er.map, black), 0.9);
  // On a grey floor a black obstacle has the floor's hue and saturation (0):
  // HS calls it floor, RGB does not.
  cv::Mat grey = floorImage(320, 240, cv::Scalar::all(120), 0.0);
  cv::rectangle(grey, black, cv::Scalar(10, 10, 10), cv::FILLED);
  t.p.set("colour.space", 1);
  ColourDetector hsGrey;
  EXPECT_LT(meanIn(t.run(hsGrey, grey).map, black), 0.1);
  t.p.set("colour.space", 0);
  ColourDetector rgbGrey;
  EXPECT_GT(meanIn(t.run(rgbGrey, grey).map, black), 0.9);
}

TEST(ColourDetector, perPixelModel_learnsVignettingThatSingleModelCannot) {
  // A floor that darkens toward the sides (Clarke fig. 5.3: up to 16 %).
  cv::Mat img(240, 320, CV_8UC3);
  for (int u = 0; u < 320; ++u) {
    const double f = 1.0 - 0.5 * std::pow((u - 160) / 160.0, 2);
    img.col(u).setTo(cv::Scalar(110 * f, 120 * f, 130 * f));
  }
  std::vector<cv::Mat> set{img, img, img};
  ColourFloorModel m;
  ASSERT_EQ(m.learnFromImages(set, {}, ColourFloorModel::Space::RGB), "");
  DetectorRun t;
  t.p.set("colour.model", 1);
  t.p.set("colour.adapt_rate", 0.0);
  ColourDetector perPixel;
  perPixel.setModel(m);
  EXPECT_LT(meanIn(t.run(perPixel, img).map, {0, 0, 320, 240}), 1e-6);
  t.p.set("colour.model", 0);
  t.p.set("colour.spread_factor", 0);  // Clarke's fixed threshold (the spread would take the vignetting in)
  t.p.set("colour.shadow_test", 0);     // darkening toward the edges is a brightness scale: the shadow test's case
  ColourDetector single;
  single.setModel(m);
  const Evidence e = t.run(single, img);
  EXPECT_GT(meanIn(e.map, {0, 0, 10, 240}), 0.9);  // the dark edges look like obstacles
}

TEST(ColourDetector, trapezoidRegion_isNarrowerAtTheTop) {
  PerceptionParams p;
  p.set("colour.region", 1);
  p.set("colour.band_fraction", 0.25);
  const cv::Mat1b r = ColourDetector::safeRegion({320, 240}, p.values, nullptr);
  EXPECT_EQ(r(239, 160), 255);
  EXPECT_EQ(r(239, 10), 0);    // outside the 0.8-wide bottom edge
  EXPECT_EQ(r(239, 40), 255);  // inside it
  EXPECT_EQ(r(181, 60), 0);    // near the top the trapezoid is only 0.4 wide
  EXPECT_EQ(r(181, 160), 255);
  EXPECT_EQ(r(170, 160), 0);   // above the region
}

TEST(ColourFloorModel, saveThenLoad_roundTrips_andBadFileIsRefused) {
  std::vector<cv::Mat> set{floorImage(32, 24, {10, 20, 30}, 3.0, 1), floorImage(32, 24, {10, 20, 30}, 3.0, 2)};
  ColourFloorModel m;
  ASSERT_EQ(m.learnFromImages(set, {}, ColourFloorModel::Space::RGB), "");
  const std::string path = ::testing::TempDir() + "floor_model.yaml";
  ASSERT_EQ(m.save(path), "");
  ColourFloorModel back;
  ASSERT_EQ(back.load(path), "");
  EXPECT_NEAR(back.mean[2], m.mean[2], 1e-6);
  EXPECT_EQ(cv::norm(back.meanMap, m.meanMap, cv::NORM_INF), 0.0);
  EXPECT_NE(back.load(::testing::TempDir() + "does_not_exist.yaml"), "");
  EXPECT_NE(ColourFloorModel{}.learnFromImages({}, {}, ColourFloorModel::Space::RGB), "");
}

TEST(EdgeDetector, blockOnPlainFloor_fillsAboveItsBottomEdgeOnly) {
  DetectorRun t;
  cv::Mat img = floorImage(320, 240, {110, 120, 130}, 1.0);
  const cv::Rect block(120, 60, 80, 70);  // bottom row 129
  cv::rectangle(img, block, cv::Scalar(30, 30, 200), cv::FILLED);
  EdgeDetector d;
  const Evidence e = t.run(d, img);
  // In the block's middle columns: obstacle up to about its bottom edge
  // (the blur moves the edge by a pixel or two), floor below.
  for (int u = 130; u < 190; u += 10) {
    int lowest = -1;
    for (int v = 239; v >= 0; --v)
      if (e.map(v, u) > 0.5f) {
        lowest = v;
        break;
      }
    EXPECT_NEAR(lowest, 129, 3) << "column " << u;
    EXPECT_EQ(e.map(0, u), 1.0f);  // filled to the top
  }
  EXPECT_EQ(cv::countNonZero(e.map.colRange(0, 100)), 0);  // plain floor: no edges
}

TEST(EdgeDetector, zeroBlurPasses_findsTheFloorTextureToo) {
  DetectorRun t;
  cv::Mat img = floorImage(320, 240, {110, 120, 130}, 12.0);  // a noisy, carpet-like floor
  EdgeDetector d;
  const double blurred = cv::sum(t.run(d, img).map)[0];
  t.p.set("edge.blur_passes", 0);
  const double raw = cv::sum(t.run(d, img).map)[0];
  EXPECT_GT(raw, 10 * (blurred + 1));  // the eight blurs are what suppresses texture
}

// Lowest row per column whose evidence is set (-1: none).
static std::vector<int> lowestRows(const cv::Mat1f& map) {
  std::vector<int> r(static_cast<size_t>(map.cols), -1);
  for (int u = 0; u < map.cols; ++u)
    for (int v = map.rows - 1; v >= 0; --v)
      if (map(v, u) > 0.5f) {
        r[static_cast<size_t>(u)] = v;
        break;
      }
  return r;
}

TEST(EdgeDetector, decimatedAnalysis_findsTheSameLowestEdgesAsFullResolution) {
  DetectorRun t;
  cv::Mat img = floorImage(640, 480, {110, 120, 130}, 8.0);  // textured: the blur must still hide it
  cv::rectangle(img, cv::Rect(100, 120, 160, 140), cv::Scalar(30, 30, 200), cv::FILLED);  // bottom row 259
  cv::rectangle(img, cv::Rect(400, 200, 120, 180), cv::Scalar(200, 190, 60), cv::FILLED);  // bottom row 379
  EdgeDetector d;
  t.p.set("edge.analysis_width_px", 0);
  const Evidence full = t.run(d, img);
  EXPECT_EQ(full.diagnostics.at("analysis_level"), 0);
  const std::vector<int> a = lowestRows(full.map);
  t.p.set("edge.analysis_width_px", 320);
  const Evidence half = t.run(d, img);
  EXPECT_EQ(half.diagnostics.at("analysis_level"), 1);
  ASSERT_EQ(half.map.size(), img.size());  // evidence stays at full resolution
  const std::vector<int> b = lowestRows(half.map);
  for (int u = 110; u < 250; u += 7) {
    EXPECT_NEAR(a[u], 259, 3) << "column " << u;
    EXPECT_NEAR(b[u], a[u], 2) << "column " << u;
  }
  for (int u = 410; u < 510; u += 7) EXPECT_NEAR(b[u], a[u], 2) << "column " << u;
  for (int u = 300; u < 380; u += 7) {  // plain (textured) floor between the blocks
    EXPECT_EQ(a[u], -1) << "column " << u;
    EXPECT_EQ(b[u], -1) << "column " << u;
  }
}

TEST(TemporalDetector, firstFrameIsZero_movedBlockIsFlagged) {
  DetectorRun t;
  TemporalDetector d;
  cv::Mat a = floorImage(320, 240, {110, 120, 130}, 0.0);
  cv::rectangle(a, cv::Rect(50, 50, 40, 40), cv::Scalar(0, 0, 0), cv::FILLED);
  const Evidence first = t.run(d, a, false);
  EXPECT_EQ(cv::countNonZero(first.map), 0);
  cv::Mat b = floorImage(320, 240, {110, 120, 130}, 0.0);
  cv::rectangle(b, cv::Rect(70, 50, 40, 40), cv::Scalar(0, 0, 0), cv::FILLED);
  const Evidence second = t.run(d, b, true);
  // Changed: columns 50..69 (block left) and 90..109 (block arrived).
  EXPECT_EQ(cv::countNonZero(second.map), 2 * 20 * 40);
  EXPECT_EQ(second.map(60, 55), 1.0f);
  EXPECT_EQ(second.map(60, 80), 0.0f);  // inside both positions: no change
}
