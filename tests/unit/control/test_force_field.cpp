#include <gtest/gtest.h>

#include "sightline/control/force_field.hpp"

using namespace sightline;

namespace {
struct Fixture {
  ParamTable table{controlParams()};
  ParamValues p{&table};
  AnalyticGroundModel ground{[] {
    Mount m;
    m.height_m = 0.2;
    m.pitch_deg = 30;
    return CameraModel::withFov(160, 120, 60.0, m);
  }()};
  // An obstacle patch: intensity 1 in the given pixel rectangle.
  cv::Mat1f patch(const cv::Rect& r) const {
    cv::Mat1f i(120, 160, 0.0f);
    i(r).setTo(1.0f);
    return i;
  }
};
}  // namespace

TEST(ForceField, obstacleOnTheLeft_pushesRight) {
  Fixture f;
  // Image columns grow toward -y: the left of the image is the robot's left.
  const ForceResult r = ForceField::resultant(f.patch({10, 60, 30, 30}), f.ground, f.p);
  EXPECT_LT(r.fy, 0.0);
  EXPECT_LT(r.fx, 0.0);  // and backward, away from something in front
  const ForceResult right = ForceField::resultant(f.patch({120, 60, 30, 30}), f.ground, f.p);
  EXPECT_GT(right.fy, 0.0);
}

TEST(ForceField, approachingObstacle_growsAndIsNearer) {
  Fixture f;
  const ForceResult far = ForceField::resultant(f.patch({60, 20, 40, 10}), f.ground, f.p);
  const ForceResult near = ForceField::resultant(f.patch({60, 100, 40, 10}), f.ground, f.p);
  EXPECT_GT(near.magnitude(), 5 * far.magnitude());
  EXPECT_GT(far.nearestObstacle_m, near.nearestObstacle_m);
  EXPECT_NEAR(near.nearestObstacle_m, f.ground.floorAtPixel(80, 109).range_m(), 0.02);
}

TEST(ForceField, emptyIntensity_noForceNoObstacle) {
  Fixture f;
  const ForceResult r = ForceField::resultant(cv::Mat1f(120, 160, 0.0f), f.ground, f.p);
  EXPECT_EQ(r.magnitude(), 0.0);
  EXPECT_EQ(r.nearestObstacle_m, 0.0);
  EXPECT_EQ(ForceField::resultant(cv::Mat1f(), f.ground, f.p).magnitude(), 0.0);
}
