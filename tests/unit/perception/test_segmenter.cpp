#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "scene.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

const FloorContact* contactAt(const std::vector<FloorContact>& cs, int column) {
  for (const auto& c : cs)
    if (c.column == column) return &c;
  return nullptr;
}

Frame frameOf(const cv::Mat& img, double t = 0) {
  Frame f;
  f.image = img;
  f.t_s = t;
  return f;
}

}  // namespace

TEST(ObstacleSegmenter, blockOnFloor_contactsAtItsBottomRowWithThatRowsRange) {
  PerceptionParams p;
  AnalyticGroundModel ground(testCamera());
  cv::Mat img = floorImage();
  const cv::Rect block(120, 60, 80, 70);  // bottom row 129
  cv::rectangle(img, block, cv::Scalar(30, 30, 200), cv::FILLED);
  ObstacleSegmenter seg;
  SegmentationResult r;
  seg.process(frameOf(img), ground, p.values, r);
  ASSERT_EQ(r.evidence.size(), 3u);
  EXPECT_EQ(r.evidence[0].first, "colour");
  EXPECT_EQ(r.obstacleMask(100, 160), 255);
  EXPECT_EQ(r.obstacleMask(200, 160), 0);
  for (int u = 125; u < 195; u += 5) {
    const FloorContact* c = contactAt(r.contacts, u);
    ASSERT_NE(c, nullptr);
    EXPECT_TRUE(c->hit);
    EXPECT_EQ(c->row, 129) << "column " << u;
    EXPECT_NEAR(c->range_m(), ground.floorAtPixel(u, 129).range_m(), 1e-9);
    EXPECT_NEAR(c->nearest.x_m, ground.floorAtPixel(u, 239).x_m, 1e-9);
  }
  // Columns beside the block are free up to the maximum range.
  const FloorContact* free = contactAt(r.contacts, 40);
  ASSERT_NE(free, nullptr);
  EXPECT_FALSE(free->hit);
  EXPECT_EQ(r.contacts.size(), 320u);
}

TEST(ObstacleSegmenter, timingsNameEveryStage) {
  PerceptionParams p;
  AnalyticGroundModel ground(testCamera());
  ObstacleSegmenter seg;
  SegmentationResult r;
  seg.process(frameOf(floorImage()), ground, p.values, r);
  std::vector<std::string> names;
  for (const auto& [n, ms] : r.timings_ms) {
    names.push_back(n);
    EXPECT_GE(ms, 0.0);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"grey", "colour", "edge", "temporal", "fusion", "contacts"}));
}

TEST(ObstacleSegmenter, aboveHorizon_isObstacleInTheMask) {
  PerceptionParams p;
  AnalyticGroundModel ground(testCamera(320, 240, 5.0));  // the horizon is inside the image
  const int h = ground.horizonRow()[160];
  ASSERT_GT(h, 10);
  ASSERT_LT(h, 230);
  ObstacleSegmenter seg;
  SegmentationResult r;
  seg.process(frameOf(floorImage()), ground, p.values, r);
  EXPECT_EQ(r.obstacleMask(h - 1, 160), 255);
  EXPECT_EQ(r.obstacleMask(0, 10), 255);
  EXPECT_EQ(r.obstacleMask(239, 160), 0);
}

TEST(ObstacleSegmenter, fusedIntensity_isTheNormalisedWeightedSum) {
  PerceptionParams p;
  p.set("fusion.w_colour", 0.2);
  p.set("fusion.w_edge", 0.6);
  p.set("fusion.w_temporal", 0.2);
  AnalyticGroundModel ground(testCamera());
  cv::Mat a = floorImage(), b = floorImage();
  cv::rectangle(a, cv::Rect(120, 60, 80, 70), cv::Scalar(30, 30, 200), cv::FILLED);
  cv::rectangle(b, cv::Rect(140, 60, 80, 70), cv::Scalar(30, 30, 200), cv::FILLED);
  ObstacleSegmenter seg;
  SegmentationResult r;
  seg.process(frameOf(a, 0), ground, p.values, r);
  seg.process(frameOf(b, 0.1), ground, p.values, r);
  ASSERT_EQ(r.evidence.size(), 3u);
  cv::Mat1f expected = 0.2 * r.evidence[0].second.map + 0.6 * r.evidence[1].second.map +
                       0.2 * r.evidence[2].second.map;
  EXPECT_LT(cv::norm(expected, r.intensity, cv::NORM_INF), 1e-5);
  // The edge fill above the block (E = 1, C = 0 there) now outweighs the threshold.
  EXPECT_EQ(r.obstacleMask(20, 180), 255);
  p.set("fusion.w_edge", 0.1);
  seg.process(frameOf(b, 0.2), ground, p.values, r);
  EXPECT_EQ(r.obstacleMask(20, 180), 0);
}

TEST(ObstacleSegmenter, disabledDetector_isNotRunNorFused) {
  PerceptionParams p;
  p.set("edge.enabled", 0);
  p.set("temporal.enabled", 0);
  AnalyticGroundModel ground(testCamera());
  ObstacleSegmenter seg;
  SegmentationResult r;
  cv::Mat img = floorImage();
  cv::rectangle(img, cv::Rect(120, 60, 80, 70), cv::Scalar(30, 30, 200), cv::FILLED);
  seg.process(frameOf(img), ground, p.values, r);
  ASSERT_EQ(r.evidence.size(), 1u);
  EXPECT_EQ(r.evidence[0].first, "colour");
  EXPECT_LT(cv::norm(r.intensity, r.evidence[0].second.map, cv::NORM_INF), 1e-6);  // weight normalised to 1
}

TEST(ObstacleSegmenter, wrongFrameSize_isRefusedWithAMessage) {
  PerceptionParams p;
  AnalyticGroundModel ground(testCamera());
  ObstacleSegmenter seg;
  SegmentationResult r;
  try {
    seg.process(frameOf(floorImage(160, 120)), ground, p.values, r);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("160x120"), std::string::npos);
  }
  EXPECT_THROW(seg.process(frameOf(cv::Mat()), ground, p.values, r), std::invalid_argument);
}

TEST(ObstacleSegmenter, greyFrame_isAccepted) {
  PerceptionParams p;
  AnalyticGroundModel ground(testCamera());
  ObstacleSegmenter seg;
  SegmentationResult r;
  cv::Mat g(240, 320, CV_8UC1, cv::Scalar(120));
  seg.process(frameOf(g), ground, p.values, r);
  EXPECT_EQ(r.obstacleMask.size(), g.size());
}

TEST(ExtractContacts, speckShorterThanMinRun_isIgnored) {
  AnalyticGroundModel ground(testCamera());
  cv::Mat1b mask(240, 320, uchar(0));
  mask(200, 50) = 255;                            // a one-pixel speck
  mask(cv::Rect(50, 100, 1, 10)).setTo(255);      // a real obstacle higher up
  const auto one = extractContacts(mask, ground, 5.0, 1);
  const auto three = extractContacts(mask, ground, 5.0, 3);
  EXPECT_EQ(contactAt(one, 50)->row, 200);
  EXPECT_EQ(contactAt(three, 50)->row, 109);
  EXPECT_TRUE(contactAt(three, 50)->hit);
}

TEST(ExtractContacts, contactBeyondMaxRange_becomesFreeRayAtMaxRange) {
  AnalyticGroundModel ground(testCamera());
  cv::Mat1b mask(240, 320, uchar(0));
  mask(cv::Rect(0, 0, 320, 5)).setTo(255);  // obstacles at the top rows, ~1.7 m
  const double far = ground.floorAtPixel(160, 4).range_m();
  ASSERT_GT(far, 1.0);
  const auto cs = extractContacts(mask, ground, 1.0);
  const FloorContact* c = contactAt(cs, 160);
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->hit);
  EXPECT_NEAR(c->range_m(), 1.0, 1e-9);
  EXPECT_LE(ground.floorAtPixel(160, c->row).range_m(), 1.0);
  EXPECT_GT(ground.floorAtPixel(160, c->row - 1).range_m(), 1.0);
  const auto inRange = extractContacts(mask, ground, 3.0);
  EXPECT_TRUE(contactAt(inRange, 160)->hit);
  EXPECT_EQ(contactAt(inRange, 160)->row, 4);
}

TEST(ExtractContacts, badMaskSize_givesNoContacts) {
  AnalyticGroundModel ground(testCamera());
  EXPECT_TRUE(extractContacts(cv::Mat1b(10, 10, uchar(0)), ground, 3.0).empty());
}

TEST(ObstacleSegmenter, columnMedianFusion_loneDetectorIsOutvoted_twoAgreeingWin) {
  AnalyticGroundModel ground(testCamera());
  cv::Mat a = floorImage(320, 240, {110, 120, 130}, 0.0);
  cv::rectangle(a, cv::Rect(120, 60, 80, 70), cv::Scalar(30, 30, 200), cv::FILLED);  // bottom row 129
  const cv::Rect patch(150, 150, 20, 30);                                              // bottom row 179
  auto run = [&](double lift, double cannyHigh) {
    PerceptionParams p;
    p.set("fusion.mode", 1);
    p.set("temporal.threshold", 10);
    p.set("edge.canny_low", cannyHigh);
    p.set("edge.canny_high", cannyHigh);
    cv::Mat b = a.clone();
    b(patch) += cv::Scalar::all(lift);  // appears in the second frame
    ObstacleSegmenter seg;
    SegmentationResult r;
    seg.process(frameOf(a, 0), ground, p.values, r);
    seg.process(frameOf(b, 0.1), ground, p.values, r);
    return *contactAt(r.contacts, 160);
  };
  // +15 grey levels: only the time derivative sees the patch (colour D = 0.01
  // is under the ramp, the blurred step is under Canny); colour and edge say
  // the block: median 129.
  const FloorContact lone = run(15, 50);
  EXPECT_TRUE(lone.hit);
  EXPECT_NEAR(lone.row, 129, 3);
  // +30 levels and the edge detector silenced: colour and time derivative
  // agree on the patch, edge says nothing: median 179.
  const FloorContact two = run(30, 1000);
  EXPECT_TRUE(two.hit);
  EXPECT_EQ(two.row, 179);
}

TEST(ObstacleSegmenter, openingRemovesThinGroutLineButKeepsBlock) {
  PerceptionParams p;
  p.set("edge.enabled", 0);
  p.set("temporal.enabled", 0);
  p.set("fusion.min_width_m", 0);  // the narrow-run filter would also remove the line; test the opening alone
  AnalyticGroundModel ground(testCamera());
  cv::Mat img = floorImage();
  cv::rectangle(img, cv::Rect(60, 0, 3, 240), cv::Scalar(20, 20, 20), cv::FILLED);  // a grout line, 3 px
  cv::rectangle(img, cv::Rect(200, 60, 40, 70), cv::Scalar(30, 30, 200), cv::FILLED);
  ObstacleSegmenter seg;
  SegmentationResult r;
  seg.process(frameOf(img), ground, p.values, r);
  EXPECT_EQ(contactAt(r.contacts, 61)->row, 239);  // without opening the line is a contact at the bottom
  p.set("fusion.open_px", 5);
  seg.process(frameOf(img), ground, p.values, r);
  EXPECT_FALSE(contactAt(r.contacts, 61)->hit);
  EXPECT_EQ(contactAt(r.contacts, 220)->row, 129);
}
