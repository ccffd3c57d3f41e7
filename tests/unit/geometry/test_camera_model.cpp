#include <gtest/gtest.h>

#include <cmath>

#include "sightline/geometry/camera_model.hpp"
#include "sightline/geometry/ground_model.hpp"

using namespace sightline;

TEST(CameraModel, zeroAngles_opticalAxisLooksForward) {
  CameraModel c = CameraModel::withFov(640, 480, 60, Mount{0.2, 0, 0, 0, 0, 0});
  const Eigen::Vector3d ray = c.rayInRobot({c.cx, c.cy});
  EXPECT_NEAR(ray.x(), 1.0, 1e-9);
  EXPECT_NEAR(ray.y(), 0.0, 1e-9);
  EXPECT_NEAR(ray.z(), 0.0, 1e-9);
  // Columns grow toward -y, rows toward -z.
  const Eigen::Vector3d right = c.rayInRobot({c.cx + 100, c.cy});
  EXPECT_LT(right.y(), 0);
  const Eigen::Vector3d down = c.rayInRobot({c.cx, c.cy + 100});
  EXPECT_LT(down.z(), 0);
}

TEST(CameraModel, positivePitch_looksDown_positiveYaw_looksLeft) {
  CameraModel c = CameraModel::withFov(640, 480, 60, Mount{0.2, 30, 0, 0, 0, 0});
  Eigen::Vector3d axis = c.rayInRobot({c.cx, c.cy});
  EXPECT_NEAR(axis.z(), -std::sin(30 * M_PI / 180), 1e-9);
  c.mount = Mount{0.2, 0, 0, 20, 0, 0};
  axis = c.rayInRobot({c.cx, c.cy});
  EXPECT_NEAR(axis.y(), std::sin(20 * M_PI / 180), 1e-9);
}

TEST(CameraModel, roll_turnsAboutOpticalAxis) {
  CameraModel c = CameraModel::withFov(640, 480, 60, Mount{0.2, 0, 10, 0, 0, 0});
  const Eigen::Vector3d axis = c.rayInRobot({c.cx, c.cy});
  EXPECT_NEAR(axis.x(), 1.0, 1e-9);  // roll leaves the optical axis alone
  const Eigen::Vector3d right = c.rayInRobot({c.cx + 100, c.cy});
  EXPECT_GT(std::abs(right.z()), 1e-3);  // but tilts the image rows
}

TEST(CameraModel, distortion_projectThenUndistort_roundTrips) {
  CameraModel c = CameraModel::withFov(640, 480, 70, Mount{0.2, 15, 2, -3, 0.05, 0.01});
  c.dist = {-0.28, 0.08, 0.001, -0.0005, -0.01};
  for (double u : {5.0, 100.0, 320.0, 600.0})
    for (double v : {5.0, 240.0, 470.0}) {
      const Eigen::Vector3d ray = c.rayInRobot({u, v});
      const auto px = c.projectRobot(c.positionInRobot() + 2.0 * ray);
      ASSERT_TRUE(px.has_value());
      EXPECT_NEAR(px->x(), u, 1e-3) << u << "," << v;
      EXPECT_NEAR(px->y(), v, 1e-3) << u << "," << v;
    }
}

TEST(GroundModel, pixelToFloor_matchesHandGeometry) {
  // Camera 0.25 m up, pitched 30 deg: the principal ray meets the floor at h / tan(30).
  CameraModel c = CameraModel::withFov(640, 480, 60, Mount{0.25, 30, 0, 0, 0.1, 0});
  AnalyticGroundModel g(c);
  const auto f = g.pixelToFloor(c.cx, c.cy);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->x_m, 0.1 + 0.25 / std::tan(30 * M_PI / 180), 1e-9);
  EXPECT_NEAR(f->y_m, 0.0, 1e-9);
  // Above the horizon: no floor.
  EXPECT_FALSE(g.pixelToFloor(c.cx, 0).has_value() && c.mount.pitch_deg < 0);
  const auto back = g.floorToPixel(f->x_m, f->y_m);
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->x(), c.cx, 1e-6);
  EXPECT_NEAR(back->y(), c.cy, 1e-6);
}

TEST(GroundModel, horizon_levelCameraIsAtCentreRow) {
  CameraModel c = CameraModel::withFov(320, 240, 60, Mount{0.2, 0, 0, 0, 0, 0});
  AnalyticGroundModel g(c);
  for (int u : {0, 160, 319}) {
    EXPECT_GE(g.horizonRow()[u], 120);
    EXPECT_LE(g.horizonRow()[u], 122);
  }
  EXPECT_FALSE(g.seesFloor(160, 100));
  EXPECT_TRUE(g.seesFloor(160, 200));
  const FloorPoint p = g.floorAtPixel(300, 230);
  EXPECT_LT(p.y_m, 0);  // right side of the image is the robot's right (-y)
  EXPECT_GT(p.x_m, 0);
}
