#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "contact_rays.hpp"
#include "sightline/mapping/local_map.hpp"

using namespace sightline;
using sightline::test::ray;

namespace {

// 4 m map of 5 cm cells, no decay: cell centres sit at odd multiples of 2.5 cm,
// so the points used below never fall on a cell edge.
LocalMapSettings settings() {
  LocalMapSettings s;
  s.size_m = 4.0;
  s.resolution_m = 0.05;
  s.decay_per_s = 0.0;
  return s;
}

int countCells(const OccupancyGrid& g, OccupancyGrid::Cell v) { return cv::countNonZero(g.cells() == v); }
}  // namespace

TEST(LocalMap, obstacleSeenFromTwoPoses_landsInOneOdometryCell_viewShiftsByTheMotion) {
  LocalMap map;
  const auto s = settings();
  // The obstacle is at odometry (1.025, 0.025); seen from the origin, then from (0.5, 0.3).
  map.update({ray(0.225, 0.025, 1.025, 0.025, true)}, Pose2D{0, 0, 0}, 0.0, s);
  ASSERT_TRUE(map.accumulating());
  EXPECT_EQ(map.toOccupancyGrid().at(1.025, 0.025), OccupancyGrid::Occupied);
  map.update({ray(0.225, -0.275, 0.525, -0.275, true)}, Pose2D{0.5, 0.3, 0}, 0.1, s);
  EXPECT_NEAR(map.logOddsAtOdom(1.025, 0.025), 2 * s.hit_logodds, 1e-5);

  const OccupancyGrid g = map.toOccupancyGrid();
  EXPECT_EQ(g.at(0.525, -0.275), OccupancyGrid::Occupied);  // where the obstacle now is, robot-centred
  EXPECT_EQ(g.at(1.025, 0.025), OccupancyGrid::Unknown);    // where it was in the first view
  EXPECT_EQ(countCells(g, OccupancyGrid::Occupied), 1);
  // The first frame's free ray, seen from the second pose.
  EXPECT_EQ(g.at(0.6 - 0.5, 0.025 - 0.3), OccupancyGrid::Free);
}

TEST(LocalMap, freeSpace_accumulatesToTheClamp_andStaysAfterTheRobotMovesOn) {
  LocalMap map;
  auto s = settings();
  const std::vector<FloorContact> fan = {ray(0.225, 0.025, 1.525, 0.025, false)};
  map.update(fan, Pose2D{0, 0, 0}, 0.0, s);
  EXPECT_NEAR(map.logOddsAtOdom(0.825, 0.025), -s.miss_logodds, 1e-5);
  for (int k = 1; k < 20; ++k) map.update(fan, Pose2D{0, 0, 0}, 0.1 * k, s);
  EXPECT_NEAR(map.logOddsAtOdom(0.825, 0.025), -s.clamp_logodds, 1e-5);

  // The robot drives 1 m forward and sees only a ray off to its left: the
  // stretch it has passed is still known free, now behind it.
  map.update({ray(0.225, 0.525, 1.025, 0.525, false)}, Pose2D{1.0, 0, 0}, 2.0, s);
  const OccupancyGrid g = map.toOccupancyGrid();
  EXPECT_EQ(g.at(-0.475, 0.025), OccupancyGrid::Free);
  EXPECT_EQ(g.at(0.525, 0.025), OccupancyGrid::Free);  // odometry (1.525, 0.025), the old ray's end
  EXPECT_EQ(g.at(0.625, 0.025), OccupancyGrid::Unknown);
  EXPECT_EQ(g.at(0.625, 0.525), OccupancyGrid::Free);
}

TEST(LocalMap, transientObstacleSeenOnce_isClearedByLaterFreeRays) {
  LocalMap map;
  const auto s = settings();
  map.update({ray(0.225, 0.025, 1.025, 0.025, true)}, Pose2D{0, 0, 0}, 0.0, s);
  EXPECT_EQ(map.toOccupancyGrid().at(1.025, 0.025), OccupancyGrid::Occupied);
  const std::vector<FloorContact> through = {ray(0.225, 0.025, 1.525, 0.025, false)};
  map.update(through, Pose2D{0, 0, 0}, 0.1, s);
  EXPECT_NE(map.toOccupancyGrid().at(1.025, 0.025), OccupancyGrid::Occupied);
  map.update(through, Pose2D{0, 0, 0}, 0.2, s);
  map.update(through, Pose2D{0, 0, 0}, 0.3, s);
  EXPECT_EQ(map.toOccupancyGrid().at(1.025, 0.025), OccupancyGrid::Free);
}

TEST(LocalMap, evidenceNotSeenAgain_decaysToUnknownWithTime) {
  LocalMap map;
  auto s = settings();
  s.decay_per_s = 0.5;
  map.update({ray(0.225, 0.025, 1.025, 0.025, true)}, Pose2D{0, 0, 0}, 10.0, s);
  map.update({}, Pose2D{0, 0, 0}, 10.5, s);
  EXPECT_NEAR(map.logOddsAtOdom(1.025, 0.025), s.hit_logodds * std::exp(-0.25), 1e-4);
  EXPECT_EQ(map.toOccupancyGrid().at(1.025, 0.025), OccupancyGrid::Occupied);
  EXPECT_EQ(map.toOccupancyGrid().at(0.625, 0.025), OccupancyGrid::Free);
  map.update({}, Pose2D{0, 0, 0}, 15.0, s);
  const OccupancyGrid g = map.toOccupancyGrid();
  EXPECT_EQ(g.at(1.025, 0.025), OccupancyGrid::Unknown);
  EXPECT_EQ(g.at(0.625, 0.025), OccupancyGrid::Unknown);
  // A time that runs backwards (a looped recording) decays nothing.
  map.update({ray(0.225, 0.025, 1.025, 0.025, true)}, Pose2D{0, 0, 0}, 20.0, s);
  const double before = map.logOddsAtOdom(1.025, 0.025);
  map.update({}, Pose2D{0, 0, 0}, 1.0, s);
  EXPECT_DOUBLE_EQ(map.logOddsAtOdom(1.025, 0.025), before);
}

TEST(LocalMap, withoutOdometry_isThePerFrameGrid) {
  LocalMap map;
  const auto s = settings();
  const std::vector<FloorContact> first = {ray(0.225, 0.025, 1.025, 0.025, true), ray(0.2, 0.1, 1.5, 0.5, false)};
  map.update(first, std::nullopt, 0.0, s);
  EXPECT_FALSE(map.accumulating());
  OccupancyGrid expected(s.size_m, s.resolution_m);
  expected.integrate(first);
  const OccupancyGrid g = map.toOccupancyGrid();
  ASSERT_EQ(g.cellsPerSide(), expected.cellsPerSide());
  EXPECT_EQ(cv::countNonZero(g.cells() != expected.cells()), 0);

  // The next frame replaces it: nothing of the first is kept.
  map.update({ray(0.225, -0.525, 0.825, -0.525, true)}, std::nullopt, 0.1, s);
  const OccupancyGrid h = map.toOccupancyGrid();
  EXPECT_EQ(h.at(1.025, 0.025), OccupancyGrid::Unknown);
  EXPECT_EQ(h.at(0.825, -0.525), OccupancyGrid::Occupied);
  // The grid handed out is a copy: the next update does not change it.
  EXPECT_EQ(g.at(1.025, 0.025), OccupancyGrid::Occupied);
}

TEST(LocalMap, accumulationOff_isThePerFrameGridEvenWithOdometry) {
  LocalMap map;
  auto s = settings();
  map.update({ray(0.225, 0.025, 1.025, 0.025, true)}, Pose2D{0, 0, 0}, 0.0, s);
  s.accumulate = false;
  map.update({ray(0.225, -0.525, 0.825, -0.525, true)}, Pose2D{0, 0, 0}, 0.1, s);
  EXPECT_FALSE(map.accumulating());
  EXPECT_EQ(map.toOccupancyGrid().at(1.025, 0.025), OccupancyGrid::Unknown);
  EXPECT_EQ(map.toOccupancyGrid().at(0.825, -0.525), OccupancyGrid::Occupied);
  // Turned back on, it starts from a clean map.
  s.accumulate = true;
  map.update({}, Pose2D{0, 0, 0}, 0.2, s);
  EXPECT_TRUE(map.accumulating());
  EXPECT_EQ(countCells(map.toOccupancyGrid(), OccupancyGrid::Unknown), map.toOccupancyGrid().cellsPerSide() * map.toOccupancyGrid().cellsPerSide());
}

TEST(LocalMap, turnBy90Degrees_viewIsTheFrameGridTurnedTheOtherWay) {
  LocalMap map;
  const auto s = settings();
  const std::vector<FloorContact> seen = {ray(0.225, 0.025, 1.025, 0.025, true),
                                          ray(0.225, 0.525, 1.525, 0.525, false),
                                          ray(0.525, -0.225, 0.525, -0.925, true)};
  map.update(seen, Pose2D{0, 0, 0}, 0.0, s);
  // Turned left by 90° on the spot, seeing nothing new: what was ahead is now on the right.
  map.update({}, Pose2D{0, 0, M_PI / 2}, 0.1, s);
  const OccupancyGrid g = map.toOccupancyGrid();
  EXPECT_EQ(g.at(0.025, -1.025), OccupancyGrid::Occupied);
  EXPECT_EQ(g.at(1.025, 0.025), OccupancyGrid::Unknown);

  // Whole-grid check: the same contacts expressed in the turned robot frame, (x, y) -> (y, -x).
  std::vector<FloorContact> turned;
  for (auto c : seen) {
    c.nearest = {c.nearest.y_m, -c.nearest.x_m};
    c.point = {c.point.y_m, -c.point.x_m};
    turned.push_back(c);
  }
  OccupancyGrid expected(s.size_m, s.resolution_m);
  expected.integrate(turned);
  ASSERT_EQ(g.cellsPerSide(), expected.cellsPerSide());
  EXPECT_EQ(cv::countNonZero(g.cells() != expected.cells()), 0);
  EXPECT_EQ(countCells(g, OccupancyGrid::Occupied), 2);
}

TEST(LocalMap, longDrive_recentresTheGrid_andKeepsEvidenceInPlace) {
  LocalMap map;
  const auto s = settings();
  map.update({ray(0.225, 0.025, 1.025, 0.025, true)}, Pose2D{0, 0, 0}, 0.0, s);
  // 1.8 m forward in 3 cm steps with a slow turn: several re-anchorings of the internal grid.
  Pose2D p;
  for (int k = 1; k <= 60; ++k) {
    p = {0.03 * k, 0.005 * k, 0.01 * k};
    map.update({}, p, 0.1 * k, s);
  }
  EXPECT_NEAR(map.logOddsAtOdom(1.025, 0.025), s.hit_logodds, 1e-5);
  EXPECT_NEAR(map.logOddsAtOdom(0.625, 0.025), -s.miss_logodds, 1e-5);
  // Robot-frame position of the obstacle at the final pose.
  const double dx = 1.025 - p.x_m, dy = 0.025 - p.y_m, c = std::cos(p.theta_rad), sn = std::sin(p.theta_rad);
  const double rx = c * dx + sn * dy, ry = -sn * dx + c * dy;
  EXPECT_NEAR(map.logOddsAtRobot(rx, ry), s.hit_logodds, 1e-5);
  const OccupancyGrid g = map.toOccupancyGrid();
  EXPECT_EQ(countCells(g, OccupancyGrid::Occupied), 1);
  int row, col;
  ASSERT_TRUE(g.cellOf(rx, ry, row, col));
  // The obstacle shows in the view cell holding it, or a neighbour (the view is resampled under a rotation).
  const cv::Mat1b around = g.cells()(cv::Rect(col - 1, row - 1, 3, 3));
  EXPECT_EQ(cv::countNonZero(around == OccupancyGrid::Occupied), 1);

  // Driving 100 m away leaves nothing of it.
  map.update({}, Pose2D{100, 0, 0}, 10.0, s);
  EXPECT_EQ(countCells(map.toOccupancyGrid(), OccupancyGrid::Occupied), 0);
  EXPECT_EQ(map.logOddsAtOdom(1.025, 0.025), 0.0);
}

TEST(LocalMap, badInput_isIgnoredOrFallsBack_neverCrashes) {
  LocalMap map;
  auto s = settings();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // A pose that is not finite: the per-frame grid.
  map.update({ray(0.225, 0.025, 1.025, 0.025, true)}, Pose2D{nan, 0, 0}, 0.0, s);
  EXPECT_FALSE(map.accumulating());
  EXPECT_EQ(map.toOccupancyGrid().at(1.025, 0.025), OccupancyGrid::Occupied);
  map.update({ray(0.225, 0.025, 1.025, 0.025, true)}, Pose2D{1e30, 0, 0}, 0.05, s);  // an odometry glitch
  EXPECT_FALSE(map.accumulating());
  // A contact that is not finite is skipped; one a kilometre away only clears what lies inside the map.
  map.update({ray(0.2, 0, nan, 0, true), ray(0.225, 0.025, 1000.0, 0.025, false)}, Pose2D{0, 0, 0}, 0.1, s);
  EXPECT_TRUE(map.accumulating());
  EXPECT_EQ(map.toOccupancyGrid().at(1.925, 0.025), OccupancyGrid::Free);
  EXPECT_EQ(countCells(map.toOccupancyGrid(), OccupancyGrid::Occupied), 0);
  // A map too large to accumulate in memory falls back to the per-frame grid.
  s.size_m = 12.5;  // 2500 cells a side: the internal grid would exceed kMaxInternalCells
  s.resolution_m = 0.005;
  map.update({ray(0.225, 0.025, 1.025, 0.025, true)}, Pose2D{0, 0, 0}, 0.2, s);
  EXPECT_FALSE(map.accumulating());
  EXPECT_EQ(map.toOccupancyGrid().at(1.025, 0.025), OccupancyGrid::Occupied);
}

TEST(LocalMap, reset_forgetsAllEvidence) {
  LocalMap map;
  const auto s = settings();
  map.update({ray(0.225, 0.025, 1.025, 0.025, true)}, Pose2D{0, 0, 0}, 0.0, s);
  map.reset();
  map.update({}, Pose2D{0, 0, 0}, 0.1, s);
  EXPECT_EQ(map.logOddsAtOdom(1.025, 0.025), 0.0);
  EXPECT_EQ(countCells(map.toOccupancyGrid(), OccupancyGrid::Occupied), 0);
}

TEST(MappingParams, localMapKeys_areDeclaredWithLabelUnitHelpGroup_andReadBack) {
  ParamTable t(mappingParams());
  for (const char* key : {"map.accumulate", "map.hit_logodds", "map.miss_logodds", "map.clamp_logodds",
                          "map.decay_per_s", "map.occupied_logodds", "map.free_logodds"}) {
    const ParamSpec* spec = t.find(key);
    ASSERT_NE(spec, nullptr) << key;
    EXPECT_FALSE(spec->label.empty()) << key;
    EXPECT_FALSE(spec->help.empty()) << key;
    EXPECT_FALSE(spec->group.empty()) << key;
  }
  EXPECT_EQ(t.find("map.decay_per_s")->unit, "1/s");
  ParamValues v(&t);
  ASSERT_TRUE(v.set("map.hit_logodds", 1.25).empty());
  ASSERT_TRUE(v.set("map.accumulate", 0).empty());
  EXPECT_FALSE(v.set("map.free_logodds", 0.0).empty());  // 0 would show every unknown cell as free
  const auto s = LocalMapSettings::fromParams(v);
  EXPECT_DOUBLE_EQ(s.hit_logodds, 1.25);
  EXPECT_FALSE(s.accumulate);
  EXPECT_DOUBLE_EQ(s.size_m, t.find("map.size_m")->def);
  // With the defaults, one observation already shows as occupied or free (as the per-frame grid does).
  const auto d = LocalMapSettings::fromParams(ParamValues(&t));
  EXPECT_GE(d.hit_logodds, d.occupied_logodds);
  EXPECT_GE(d.miss_logodds, d.free_logodds);
}
