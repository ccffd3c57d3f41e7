#include <gtest/gtest.h>

#include <cmath>

#include "sightline/geometry/ground_model.hpp"
#include "sightline/eval/ranging.hpp"

using namespace sightline;

namespace {
CameraModel wideLowCamera() {
  CameraModel c = CameraModel::withFov(320, 240, 120.0, Mount{0.08, 25, 0, 0, 0.05, 0});
  return c;
}

FloorContact hitAt(const AnalyticGroundModel& g, int u, int v) {
  FloorContact c;
  c.column = u;
  c.row = v;
  c.point = g.floorAtPixel(u, v);
  c.hit = true;
  return c;
}
}  // namespace

TEST(RangingDistance, nearestContactInsideSpan_isTaken_fromTheCamera) {
  const CameraModel cam = wideLowCamera();
  const AnalyticGroundModel g(cam);
  std::vector<FloorContact> contacts;
  // A near contact outside the span, a far and a middle one inside it.
  contacts.push_back(hitAt(g, 100, 230));
  contacts.push_back(hitAt(g, 160, 150));
  contacts.push_back(hitAt(g, 165, 180));
  FloorContact miss = hitAt(g, 170, 235);
  miss.hit = false;  // free ray: never a perceived distance
  contacts.push_back(miss);
  const ColumnSpan span{150, 170, true};
  const double d = perceivedDistance(contacts, cam, span);
  const FloorPoint p = g.floorAtPixel(165, 180);
  EXPECT_NEAR(d, std::hypot(p.x_m - 0.05, p.y_m), 1e-9);
  // The camera offset matters: from the robot centre it would be 5 cm more for a ball ahead.
  EXPECT_LT(d, p.range_m());
}

TEST(RangingDistance, noHitInSpanOrOutOfView_isNaN) {
  const CameraModel cam = wideLowCamera();
  const AnalyticGroundModel g(cam);
  const std::vector<FloorContact> contacts{hitAt(g, 10, 200)};
  EXPECT_TRUE(std::isnan(perceivedDistance(contacts, cam, ColumnSpan{100, 120, true})));
  EXPECT_TRUE(std::isnan(perceivedDistance(contacts, cam, ColumnSpan{0, 20, false})));
}

TEST(RangingSpan, ballAheadAndToTheLeft_spansColumnsLeftOfCentre) {
  const CameraModel cam = wideLowCamera();
  sim::Ball ahead{{0.05 + 0.3, 0.0}, 0.02, {}};
  sim::Ball left{{0.05 + 0.3 * std::cos(0.5), 0.3 * std::sin(0.5)}, 0.02, {}};
  sim::Ball behind{{-0.5, 0.0}, 0.02, {}};
  const ColumnSpan a = ballColumnSpan(cam, ahead), l = ballColumnSpan(cam, left), b = ballColumnSpan(cam, behind);
  ASSERT_TRUE(a.inView);
  ASSERT_TRUE(l.inView);
  EXPECT_FALSE(b.inView);
  EXPECT_LE(a.u0, 160);
  EXPECT_GE(a.u1, 159);
  EXPECT_LT(l.u1, a.u0);  // columns grow toward -y (right), so left is smaller u
  // The span is about as wide as the ball's angular size: 2 * atan(r / d) * fx.
  const double expected = 2 * std::atan(0.02 / 0.3) * cam.fx;
  EXPECT_NEAR(a.u1 - a.u0, expected, 0.35 * expected);
}

TEST(RangingExperiment, groundTruthMethod_perceivesBallsShortOfTheirCentres) {
  // One close position, ground-truth labels only (fast): every ball is seen,
  // and the bottom of a ball's silhouette projects to a floor point a little
  // nearer than its centre, so perceived < actual, by less than a ball radius or so.
  RangingMethod gt;
  gt.name = "ground-truth mask";
  static const ParamTable table({{"contacts.max_range_m", "", "m", ParamType::Double, 3.0, 0.1, 20, 0.1, "", "", {}},
                                 {"contacts.min_run_px", "", "px", ParamType::Int, 3, 1, 50, 1, "", "", {}}});
  gt.params = ParamValues(&table);
  gt.groundTruth = true;
  const RangingResult r = runRangingExperiment({gt}, {0.15}, 1);
  ASSERT_EQ(r.perceived_m.size(), 1u);
  ASSERT_EQ(r.perceived_m[0][0].size(), 5u);
  EXPECT_EQ(r.missed[0][0], 0);
  for (double p : r.perceived_m[0][0]) {
    EXPECT_LT(p, 0.15 - 0.001);
    EXPECT_GT(p, 0.15 - 0.03);
  }
  EXPECT_GT(r.meanRelError[0][0], 0.0);
  const cv::Mat3b plot = drawRangingPlot(r);
  EXPECT_GT(plot.cols, 800);
}

TEST(RangingExperiment, clarkeDistances_are500To100Every50) {
  const auto d = clarkeRangingDistances();
  ASSERT_EQ(d.size(), 9u);
  EXPECT_DOUBLE_EQ(d.front(), 0.5);
  EXPECT_DOUBLE_EQ(d.back(), 0.1);
}
