#include <gtest/gtest.h>

#include <limits>

#include "contact_rays.hpp"
#include "sightline/mapping/occupancy_grid.hpp"

using namespace sightline;
using sightline::test::ray;

TEST(OccupancyGrid, hitRay_freeUpToContact_occupiedAtIt_unknownBeyondAndBehind) {
  OccupancyGrid g(4.0, 0.05);
  g.integrate({ray(0.2, 0.0, 1.0, 0.0, true)});
  EXPECT_EQ(g.at(0.21, 0.0), OccupancyGrid::Free);
  EXPECT_EQ(g.at(0.6, 0.0), OccupancyGrid::Free);
  EXPECT_EQ(g.at(1.0, 0.0), OccupancyGrid::Occupied);
  EXPECT_EQ(g.at(1.3, 0.0), OccupancyGrid::Unknown);
  EXPECT_EQ(g.at(0.1, 0.0), OccupancyGrid::Unknown);   // the camera's blind spot
  EXPECT_EQ(g.at(0.6, 0.3), OccupancyGrid::Unknown);   // beside the ray
  EXPECT_EQ(g.at(-0.5, 0.0), OccupancyGrid::Unknown);  // behind the robot
}

TEST(OccupancyGrid, freeRay_hasNoOccupiedCell) {
  OccupancyGrid g(4.0, 0.05);
  g.integrate({ray(0.2, 0.1, 1.5, 0.5, false)});
  EXPECT_EQ(cv::countNonZero(g.cells() == OccupancyGrid::Occupied), 0);
  EXPECT_EQ(g.at(1.5, 0.5), OccupancyGrid::Free);
  EXPECT_EQ(g.at(0.59, 0.22), OccupancyGrid::Free);  // a point on the ray, inside a cell
}

TEST(OccupancyGrid, neighbouringRayThroughAContact_doesNotEraseIt) {
  OccupancyGrid g(4.0, 0.05);
  // The first ray stops at (1, 0); the second passes through that cell.
  g.integrate({ray(0.2, 0.0, 1.0, 0.0, true), ray(0.2, 0.0, 1.8, 0.0, false)});
  EXPECT_EQ(g.at(1.0, 0.0), OccupancyGrid::Occupied);
  EXPECT_EQ(g.at(1.5, 0.0), OccupancyGrid::Free);
}

TEST(OccupancyGrid, cellLayout_forwardIsUpLeftIsLeft) {
  OccupancyGrid g(2.0, 0.1);
  ASSERT_EQ(g.cellsPerSide(), 20);
  int r, c;
  ASSERT_TRUE(g.cellOf(0.95, 0.95, r, c));
  EXPECT_EQ(r, 0);  // far forward
  EXPECT_EQ(c, 0);  // far left
  ASSERT_TRUE(g.cellOf(-0.95, -0.95, r, c));
  EXPECT_EQ(r, 19);
  EXPECT_EQ(c, 19);
  double x, y;
  g.cellCentre(3, 12, x, y);
  ASSERT_TRUE(g.cellOf(x, y, r, c));
  EXPECT_EQ(r, 3);
  EXPECT_EQ(c, 12);
  EXPECT_FALSE(g.cellOf(1.01, 0, r, c));
  EXPECT_EQ(g.at(5.0, 0.0), OccupancyGrid::Unknown);
}

TEST(OccupancyGrid, clear_forgetsEverything) {
  OccupancyGrid g(2.0, 0.1);
  g.integrate({ray(0.1, 0, 0.8, 0, true)});
  g.clear();
  EXPECT_EQ(cv::countNonZero(g.cells() != OccupancyGrid::Unknown), 0);
}

TEST(OccupancyGrid, badSize_isRefused) {
  EXPECT_THROW(OccupancyGrid(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(5.0, -1.0), std::invalid_argument);
  EXPECT_THROW(OccupancyGrid(1e9, 1e-6), std::invalid_argument);
  OccupancyGrid empty;
  empty.integrate({ray(0.1, 0, 0.8, 0, true)});  // a default grid ignores contacts
  EXPECT_EQ(empty.at(0.5, 0), OccupancyGrid::Unknown);
}

TEST(MappingParams, declareSizeAndResolution) {
  const auto specs = mappingParams();
  ParamTable t(specs);
  ASSERT_NE(t.find("map.size_m"), nullptr);
  ASSERT_NE(t.find("map.resolution_m"), nullptr);
  EXPECT_GT(t.find("map.size_m")->def, 0);
}

TEST(OccupancyGrid, rayNotFinite_isSkipped_farRayIsClippedToTheGrid) {
  OccupancyGrid g(2.0, 0.1);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  g.integrate({ray(0.1, 0, nan, 0, true), ray(0.1, 0, inf, 0, false), ray(nan, 0.3, 0.8, 0.3, false)});
  EXPECT_EQ(cv::countNonZero(g.cells() != OccupancyGrid::Unknown), 0);
  g.integrate({ray(0.15, -0.35, 1e6, -0.35, false)});
  EXPECT_EQ(g.at(0.95, -0.35), OccupancyGrid::Free);
  EXPECT_EQ(g.at(0.05, -0.35), OccupancyGrid::Unknown);
}

TEST(OccupancyGrid, diagonalRay_marksAnUnbrokenChainOfCells) {
  OccupancyGrid g(4.0, 0.05);
  g.integrate({ray(0.21, 0.03, 1.73, 0.91, false)});
  // Every point on the way lies in a free cell, and the free cells are one 4-connected chain with nothing extra.
  int r0, c0, r1, c1;
  ASSERT_TRUE(g.cellOf(0.21, 0.03, r0, c0));
  ASSERT_TRUE(g.cellOf(1.73, 0.91, r1, c1));
  for (int k = 0; k <= 100; ++k) {
    const double t = k / 100.0;
    EXPECT_EQ(g.at(0.21 + t * 1.52, 0.03 + t * 0.88), OccupancyGrid::Free) << t;
  }
  EXPECT_EQ(cv::countNonZero(g.cells() == OccupancyGrid::Free), std::abs(r1 - r0) + std::abs(c1 - c0) + 1);
}
