#include <gtest/gtest.h>

#include "sightline/control/arbiter.hpp"
#include "sightline/control/clearance.hpp"

#include <opencv2/imgproc.hpp>

using namespace sightline;

namespace {
OccupancyGrid freeGrid() {
  OccupancyGrid g(4.0, 0.02);
  g.cells().setTo(OccupancyGrid::Free);
  return g;
}
void wall(OccupancyGrid& g, double x0, double x1, double y0, double y1) {
  for (double x = x0; x <= x1; x += 0.01)
    for (double y = y0; y <= y1; y += 0.01) {
      int r, c;
      if (g.cellOf(x, y, r, c)) g.cells()(r, c) = OccupancyGrid::Occupied;
    }
}
ClearanceEnvelope envelopeOf(const OccupancyGrid& g) {
  NavWorld w;
  w.build(g, nullptr, 0, {}, 0.1);
  return ClearanceEnvelope::fromWorld(w, 0.16, 1.5, BrakeRule{});
}
}  // namespace

TEST(NavWorld, sweep_stopsTheFootprintShortOfTheWall_andTurningInPlaceIsClear) {
  OccupancyGrid g = freeGrid();
  wall(g, 1.0, 1.04, -2, 2);
  NavWorld w;
  w.build(g, nullptr, 0, {}, 0.1);
  EXPECT_NEAR(w.sweep({0.3, 0}, 0.16, 2.0), 1.0 - 0.16, 0.04);
  EXPECT_DOUBLE_EQ(w.sweep({-0.3, 0}, 0.16, 2.0), 2.0);  // nothing behind
  EXPECT_GT(w.sweep({0, 1.0}, 0.16, 2.0), 0.0);
  EXPECT_GT(w.sweep({0.3, 0.9}, 0.16, 1.0), w.sweep({0.3, 0}, 0.16, 1.0));  // an arc turning away runs farther
}

TEST(NavWorld, besideAWallInsideTheMargin_canStillLeaveButNotCloseIn) {
  OccupancyGrid g = freeGrid();
  wall(g, -2, 2, 0.14, 0.18);  // wall on the left, 0.14 m from the centre (inside radius 0.16)
  NavWorld w;
  w.build(g, nullptr, 0, {}, 0.1);
  EXPECT_GT(w.sweep({0.3, 0}, 0.16, 1.0), 0.9);   // parallel: fine
  EXPECT_GT(w.sweep({0.3, -1.0}, 0.16, 1.0), 0.5);  // away from it
  EXPECT_LT(w.sweep({0.3, 2.0}, 0.16, 1.0), 0.05);  // into it: no
}

TEST(NavWorld, persistence_singleHitCellsDoNotCount) {
  // Without a LocalMap the grid's Occupied cells count as they are; with one,
  // only cells with enough evidence (tested through the pipeline closed loop).
  OccupancyGrid g = freeGrid();
  wall(g, 0.5, 0.52, -0.1, 0.1);
  NavWorld w;
  w.build(g, nullptr, 5.0, {}, 0.1);
  EXPECT_FALSE(w.obstaclePoints().empty());
  w.build(g, nullptr, 0, {{0.05, 0.0}}, 0.1);  // an extra point under the robot is dropped
  EXPECT_EQ(w.obstaclePoints().size(), w.mapPointCount());
}

TEST(ClearanceEnvelope, wallAhead_forwardLimitedToZero_turningAndReversingAllowed) {
  OccupancyGrid g = freeGrid();
  wall(g, 0.22, 0.26, -2, 2);
  const ClearanceEnvelope e = envelopeOf(g);
  ASSERT_TRUE(e.valid);
  EXPECT_EQ(e.limit({0.4, 0.0}).v_mps, 0.0);
  const Twist turn = e.limit({0.0, 1.0});
  EXPECT_DOUBLE_EQ(turn.w_radps, 1.0);  // turning in place near the wall
  EXPECT_DOUBLE_EQ(e.limit({-0.2, 0.0}).v_mps, -0.2);
  const Twist fwdLeft = e.limit({0.4, 1.0});  // forward and turning: the turn stays, the push goes
  EXPECT_LT(fwdLeft.v_mps, 0.05);
  EXPECT_DOUBLE_EQ(fwdLeft.w_radps, 1.0);
}

TEST(ClearanceEnvelope, speedFallsWithFreeTravel_timeToContactBound) {
  OccupancyGrid g = freeGrid();
  wall(g, 1.2, 1.24, -2, 2);
  const ClearanceEnvelope e = envelopeOf(g);
  const double v = e.limit({0.5, 0.0}).v_mps;
  const double free = e.freeTravel({1.0, 0.0});
  EXPECT_NEAR(free, 1.2 - 0.16, 0.04);
  EXPECT_LE(v, (free - e.rule.stop_m) / e.rule.ttc_s + 1e-9);
  EXPECT_GT(v, 0.3);
  OccupancyGrid open = freeGrid();
  EXPECT_DOUBLE_EQ(envelopeOf(open).limit({0.5, 0.2}).v_mps, 0.5);  // nothing near: untouched
}

TEST(Arbiter, assistedWithEnvelope_operatorHoldingForwardTowardWallIsStopped) {
  OccupancyGrid g = freeGrid();
  wall(g, 0.2, 0.24, -2, 2);  // 4 cm beyond the footprint: inside the reserve
  Arbiter a;
  a.setMode(DriveMode::Assisted);
  a.operatorCommand({0.4, 0.0}, 1.0);
  a.perceptionCommand({0.2, 0.0}, envelopeOf(g), 1.0);
  ArbiterOutput o = a.update(1.0);
  EXPECT_EQ(o.command.v_mps, 0.0);
  EXPECT_EQ(o.reason, "assisted (braking)");
  a.operatorCommand({0.0, -1.0}, 1.1);  // turning away on the spot is allowed
  EXPECT_DOUBLE_EQ(a.update(1.1).command.w_radps, -1.0);
}

// The clearance comes from bucketed obstacle cells, not a distance transform:
// it must agree with OpenCV's exact distance transform (DIST_MASK_PRECISE) at every cell, on
// sparse points, walls, a full row and a lone obstacle in a corner.
TEST(NavWorld, clearanceAgreesWithOpenCvsExactDistanceTransformEverywhere) {
  cv::RNG rng(7);
  for (int trial = 0; trial < 6; ++trial) {
    OccupancyGrid g(2.0, 0.02);  // 100 x 100 cells
    g.cells().setTo(OccupancyGrid::Free);
    const int n = g.cellsPerSide();
    if (trial == 0) g.cells()(0, n - 1) = OccupancyGrid::Occupied;
    if (trial == 1) g.cells().row(n / 3).setTo(OccupancyGrid::Occupied);
    for (int k = 0; k < (trial < 2 ? 0 : 5 * trial * trial); ++k)
      g.cells()(rng.uniform(0, n), rng.uniform(0, n)) = OccupancyGrid::Occupied;
    if (trial == 5) cv::line(g.cells(), {3, 90}, {80, 10}, OccupancyGrid::Occupied, 2);
    NavWorld w;
    w.build(g, nullptr, 0, {}, 0.0);
    cv::Mat1b notObstacle = g.cells() != OccupancyGrid::Occupied;
    cv::Mat1f dist;
    cv::distanceTransform(notObstacle, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    double worst = 0;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        double x, y;
        g.cellCentre(r, c, x, y);
        const double want = std::max(0.0, (dist(r, c) - 0.5) * g.resolution_m());
        const double full = w.clearance(x, y);
        worst = std::max(worst, std::abs(full - want));
        // Up to a bound: exact below it, the bound above it.
        worst = std::max(worst, std::abs(w.clearance(x, y, 0.2) - std::min(full, 0.2)));
      }
    EXPECT_LT(worst, 1e-5) << "trial " << trial;
  }
  NavWorld empty;
  OccupancyGrid g(2.0, 0.02);
  g.cells().setTo(OccupancyGrid::Free);
  empty.build(g, nullptr, 0, {}, 0.0);
  EXPECT_GT(empty.clearance(0.5, 0.5), 10.0);  // no obstacle: far
}
