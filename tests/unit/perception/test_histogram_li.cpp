#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "scene.hpp"
#include "sightline/perception/detectors.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

Evidence runOn(Detector& d, PerceptionParams& p, const cv::Mat& img) {
  Frame f;
  f.image = img;
  cv::Mat1b g;
  cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  DetectorInput in;
  in.frame = &f;
  in.gray = &g;
  in.params = &p.values;
  Evidence e;
  d.detect(in, e);
  return e;
}

double meanIn(const cv::Mat1f& m, const cv::Rect& r) { return cv::mean(m(r))[0]; }

}  // namespace

TEST(HistogramDetector, colourOrBrightnessAbsentFromReference_isObstacle) {
  PerceptionParams p;
  cv::Mat img = floorImage(320, 240, {60, 110, 160}, 3.0);  // a saturated brown floor
  const cv::Rect red(40, 60, 60, 60), dark(200, 60, 60, 60);
  cv::rectangle(img, red, cv::Scalar(40, 40, 220), cv::FILLED);  // other hue, similar brightness
  img(dark) *= 0.4;                                              // same hue, darker
  HistogramDetector d;
  const Evidence e = runOn(d, p, img);
  EXPECT_GT(meanIn(e.map, red), 0.95);
  EXPECT_GT(meanIn(e.map, dark), 0.95);
  EXPECT_LT(meanIn(e.map, {0, 150, 320, 90}), 0.01);
  EXPECT_LT(meanIn(e.map, {120, 0, 60, 240}), 0.01);
}

TEST(LiDetector, brightBoxInVisualDomain_givesItsBoxAndBottomMidPoint) {
  PerceptionParams p;
  cv::Mat img = floorImage(320, 240, cv::Scalar::all(80), 2.0);  // dark floor: binarises to 0
  const cv::Rect box(100, 130, 60, 50);                           // bottom row 179
  cv::rectangle(img, box, cv::Scalar::all(220), cv::FILLED);
  cv::rectangle(img, cv::Rect(230, 20, 40, 40), cv::Scalar::all(220), cv::FILLED);  // above the lower 3/5
  LiDetector d;
  const Evidence e = runOn(d, p, img);
  ASSERT_EQ(d.boxes().size(), 1u);
  const cv::Rect found = d.boxes()[0].box;
  EXPECT_NEAR(found.x, box.x, 2);
  EXPECT_NEAR(found.y, box.y, 2);
  EXPECT_NEAR(found.br().x, box.br().x, 2);
  EXPECT_NEAR(found.br().y, box.br().y, 2);
  EXPECT_NEAR(d.boxes()[0].bottomMid.x, 129, 2);
  EXPECT_NEAR(d.boxes()[0].bottomMid.y, 179, 2);
  EXPECT_GT(meanIn(e.map, box), 0.95);
  EXPECT_EQ(meanIn(e.map, {230, 20, 40, 40}), 0.0);
  EXPECT_EQ(e.diagnostics.at("domain_top_row"), 96);
}

TEST(LiDetector, longStraightEdge_isAWallLineNotABox) {
  PerceptionParams p;
  cv::Mat img = floorImage(320, 240, cv::Scalar::all(80), 2.0);
  // A bright wall filling the image above a slanted base line.
  std::vector<cv::Point> wall{{0, 0}, {319, 0}, {319, 150}, {0, 210}};
  cv::fillConvexPoly(img, wall, cv::Scalar::all(200));
  LiDetector d;
  runOn(d, p, img);
  EXPECT_TRUE(d.boxes().empty());
  ASSERT_FALSE(d.lines().empty());
  // Some segment follows the base line: slope -60/319.
  bool along = false;
  for (const auto& l : d.lines()) {
    const double dx = l[2] - l[0], dy = l[3] - l[1];
    if (std::abs(dx) > 50 && std::abs(dy / dx + 60.0 / 319.0) < 0.03) along = true;
  }
  EXPECT_TRUE(along);
}

TEST(ObstacleSegmenter, liEnabled_reportsBoxesWithFloorPointsAndLines) {
  PerceptionParams p;
  p.set("li.enabled", 1);
  AnalyticGroundModel ground(testCamera());
  cv::Mat img = floorImage(320, 240, cv::Scalar::all(80), 2.0);
  cv::rectangle(img, cv::Rect(100, 130, 60, 50), cv::Scalar::all(220), cv::FILLED);
  ObstacleSegmenter seg;
  SegmentationResult r;
  Frame f;
  f.image = img;
  seg.process(f, ground, p.values, r);
  ASSERT_EQ(r.boxes.size(), 1u);
  EXPECT_TRUE(r.boxes[0].onFloor);
  EXPECT_NEAR(r.boxes[0].floor.range_m(),
              ground.floorAtPixel(r.boxes[0].bottomMid.x, r.boxes[0].bottomMid.y).range_m(), 1e-9);
  ASSERT_EQ(r.evidence.back().first, "li");
  EXPECT_EQ(shownEvidence(r, "li"), &r.evidence.back().second.map);
  EXPECT_EQ(shownEvidence(r, "fused"), &r.obstacleMask);
  EXPECT_EQ(shownEvidence(r, "histogram"), nullptr);  // histogram is not enabled
  // The overlays travel in the detector's own evidence too.
  EXPECT_EQ(r.evidence.back().second.boxes.size(), r.boxes.size());
}

TEST(PerceptionParams, everySpecIsWellFormed) {
  ParamTable t(perceptionParams());  // throws on a duplicate key
  for (const auto& s : t.specs()) {
    EXPECT_NE(s.key.find('.'), std::string::npos) << s.key;
    EXPECT_FALSE(s.label.empty()) << s.key;
    EXPECT_FALSE(s.help.empty()) << s.key;
    EXPECT_FALSE(s.group.empty()) << s.key;
    if (s.type == ParamType::Choice) {
      EXPECT_LT(s.def, s.choices.size()) << s.key;
    } else {
      EXPECT_LE(s.min, s.def) << s.key;
      EXPECT_LE(s.def, s.max) << s.key;
      EXPECT_GT(s.step, 0) << s.key;
    }
  }
}
