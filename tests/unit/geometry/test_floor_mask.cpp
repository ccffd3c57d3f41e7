#include <gtest/gtest.h>

#include "sightline/geometry/floor_mask.hpp"

using namespace sightline;

TEST(FloorMask, matchesSeesFloor_andRangeLimitCutsFarRows) {
  const CameraModel cam = CameraModel::withFov(160, 120, 70, Mount{0.2, 20, 0, 0, 0, 0});
  const AnalyticGroundModel g(cam);
  const cv::Mat1b all = floorVisibleMask(g);
  int seen = 0;
  for (int v = 0; v < g.height(); ++v)
    for (int u = 0; u < g.width(); ++u) {
      EXPECT_EQ(all(v, u) != 0, g.seesFloor(u, v)) << u << "," << v;
      seen += g.seesFloor(u, v);
    }
  ASSERT_GT(seen, 0);
  const cv::Mat1b near = floorVisibleMask(g, 1.0);
  EXPECT_LT(cv::countNonZero(near), seen);
  EXPECT_GT(cv::countNonZero(near), 0);
  for (int v = 0; v < g.height(); ++v)
    for (int u = 0; u < g.width(); ++u)
      if (near(v, u)) {
        EXPECT_LE(g.floorAtPixel(u, v).range_m(), 1.0);
      }
  // The bottom row is nearest: seen within 1 m; the horizon side is not.
  EXPECT_EQ(near(g.height() - 1, g.width() / 2), 255);
}
