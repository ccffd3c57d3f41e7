// Li's MIBDM (seed 001): ranging from four spots on two parallel floor lines
// (eqs 3-7, 11), the lines' orientation, the visual domain, the spot finder,
// the paper's error metrics (eqs 23-24), map coordinates from odometry
// (eqs 12-15) and ground.model=four_spot.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "sightline/geometry/four_spot.hpp"
#include "sightline/geometry/four_spot_ground.hpp"

using namespace sightline;

namespace {

CameraModel fsCamera(double pitch_deg, double yaw_deg = 0) {
  return CameraModel::withFov(640, 480, 60, Mount{0.5, pitch_deg, 0, yaw_deg, 0.1, 0});
}

// The four spots of floor lines at y = +-0.1 m, x = 1.0 and 1.8 m, as the camera sees them.
FourSpots fsProjected(const CameraModel& c) {
  FourSpots s;
  const double xs[2] = {1.0, 1.8};
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < 2; ++k) s.px[side * 2 + k] = *c.projectRobot({xs[k], side == 0 ? 0.1 : -0.1, 0.0});
  return s;
}

Mibdm fsMibdm(const CameraModel& c) {
  std::string err;
  auto m = Mibdm::fromSpots(fsProjected(c), MibdmSetup::fromCamera(c, 0.1, -c.mount.x_m), err);
  EXPECT_TRUE(m) << err;
  return *m;
}

cv::Mat3b fsNoisyGrey(int w, int h, unsigned seed) {
  cv::Mat3b img(h, w);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) img(y, x)[c] = cv::saturate_cast<uchar>(120 + 20 * ((x / 16 + y / 16) % 2) + n(rng));
  return img;
}

void fsDrawSpot(cv::Mat3b& img, double cu, double cv_, double sigma, double gain = 400) {
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double g = gain * std::exp(-0.5 * ((x - cu) * (x - cu) + (y - cv_) * (y - cv_)) / (sigma * sigma));
      img(y, x)[2] = cv::saturate_cast<uchar>(img(y, x)[2] + g);
      img(y, x)[1] = cv::saturate_cast<uchar>(img(y, x)[1] + 0.05 * g);
    }
}

}  // namespace

TEST(FourSpot, RangeAndLateralFromTheLinesMatchTheFloorOnAPitchedCamera) {
  const CameraModel c = fsCamera(20);
  const Mibdm m = fsMibdm(c);
  EXPECT_NEAR(m.pitch_rad() * 180 / M_PI, 20.0, 1e-6);
  EXPECT_NEAR(m.yaw_rad(), 0.0, 1e-9);
  for (double x : {0.9, 1.4, 2.2, 3.0})
    for (double y : {-0.4, 0.0, 0.25}) {
      const auto px = c.projectRobot({x, y, 0.0});
      ASSERT_TRUE(px);
      const auto p = mibdmFloorPoint(m, px->x(), px->y(), 0.0);
      if (!m.inVisualDomain(px->y())) {
        EXPECT_FALSE(p);
        continue;
      }
      ASSERT_TRUE(p) << x << "," << y;
      EXPECT_NEAR(p->x(), x, 1e-6 * x);
      EXPECT_NEAR(p->y(), y, 1e-6);
    }
  // Eq 7 as printed gives the depth along the optical axis: on a pitched camera
  // it is off the floor distance by several percent near the robot.
  const auto near = c.projectRobot({1.0, 0.0, 0.0});
  EXPECT_GT(std::abs(m.distanceEq7(near->y()) - 1.0), 0.03);
}

TEST(FourSpot, Eq7AsPrintedIsExactForALevelCamera) {
  const CameraModel c = fsCamera(0);
  const Mibdm m = fsMibdm(c);
  EXPECT_NEAR(m.pitch_rad(), 0.0, 1e-9);
  for (double x : {1.2, 2.0, 4.0}) {
    const auto px = c.projectRobot({x, 0.2, 0.0});
    EXPECT_NEAR(m.distanceEq7(px->y()), x, 1e-6 * x);
    EXPECT_NEAR(m.distance(px->y()), x, 1e-6 * x);
    EXPECT_NEAR(m.width(px->x(), c.projectRobot({x, -0.3, 0.0})->x(), px->y()), 0.5, 1e-6);  // eq 6
  }
}

TEST(FourSpot, TheLinesHeadingIsRecoveredFromTheVanishingPoint) {
  const Mibdm m = fsMibdm(fsCamera(25, -4));  // camera turned right: the lines head 4 deg left of its axis
  EXPECT_NEAR(m.pitch_rad() * 180 / M_PI, 25.0, 0.05);
  EXPECT_NEAR(m.yaw_rad() * 180 / M_PI, 4.0, 0.05);
}

TEST(FourSpot, TheVisualDomainIsTheLowerThreeFifths) {
  const Mibdm m = fsMibdm(fsCamera(20));
  EXPECT_FALSE(m.inVisualDomain(0.4 * 480 - 1));
  EXPECT_TRUE(m.inVisualDomain(0.4 * 480 + 1));
  EXPECT_TRUE(m.inVisualDomain(479));
  EXPECT_FALSE(m.inVisualDomain(m.vanishingRow()));
}

TEST(FourSpot, SpotsThatDoNotMakeTwoLinesAreRefusedWithAReason) {
  const CameraModel c = fsCamera(20);
  const MibdmSetup setup = MibdmSetup::fromCamera(c, 0.1);
  std::string err;
  FourSpots s = fsProjected(c);
  FourSpots flat = s;
  flat.px[1].y() = flat.px[0].y();
  EXPECT_FALSE(Mibdm::fromSpots(flat, setup, err));
  EXPECT_NE(err.find("one scan line"), std::string::npos) << err;
  FourSpots swapped = s;
  std::swap(swapped.px[0], swapped.px[2]);
  std::swap(swapped.px[1], swapped.px[3]);
  EXPECT_FALSE(Mibdm::fromSpots(swapped, setup, err));
  EXPECT_NE(err.find("right"), std::string::npos) << err;
  FourSpots diverging = s;  // far spots wider apart than the near ones: not a floor seen from above
  diverging.px[1].x() -= 80, diverging.px[3].x() += 80;
  EXPECT_FALSE(Mibdm::fromSpots(diverging, setup, err));
  EXPECT_NE(err.find("diverge"), std::string::npos) << err;
  FourSpots nan = s;
  nan.px[3].x() = std::nan("");
  EXPECT_FALSE(Mibdm::fromSpots(nan, setup, err));
  EXPECT_NE(err.find("finite"), std::string::npos) << err;
}

TEST(FourSpot, ErrorMetricsReproduceThePapersTable1Figures) {
  // Table 1: Point I truth (1104,120), measured (1102,119): 2.1 cm, 0.2 %; Point II 7.87 cm, 0.6 %.
  EXPECT_NEAR(liRangeError({1102, 119}, {1104, 120}), 2.1, 0.01);
  EXPECT_NEAR(100 * liRelativeError({1102, 119}, {1104, 120}), 0.2, 0.01);
  EXPECT_NEAR(liRangeError({1260, 71}, {1252, 73}), 7.87, 0.01);
  EXPECT_NEAR(100 * liRelativeError({1260, 71}, {1252, 73}), 0.66, 0.01);
  // Eq 23 ignores the direction of the error, eq 24 does not.
  EXPECT_NEAR(liRangeError({0, 100}, {100, 0}), 0.0, 1e-12);
  EXPECT_NEAR(liRelativeError({0, 100}, {100, 0}), std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(std::isnan(liRelativeError({1, 1}, {0, 0})));
}

TEST(FourSpot, MapCoordinatesFromOdometryRotateThePoint) {
  const Eigen::Vector2d ahead = mapFromOdometry(2.0, 0.5, 0.0, 10, 20);
  EXPECT_NEAR(ahead.x(), 10.5, 1e-12);
  EXPECT_NEAR(ahead.y(), 22.0, 1e-12);
  const Eigen::Vector2d turned = mapFromOdometry(2.0, 0.5, M_PI / 2, 10, 20);  // heading along +X
  EXPECT_NEAR(turned.x(), 12.0, 1e-12);
  EXPECT_NEAR(turned.y(), 19.5, 1e-12);
  for (double th : {0.3, -1.1, 2.5})
    EXPECT_NEAR((mapFromOdometry(2.0, 0.5, th, 0, 0)).norm(), std::hypot(2.0, 0.5), 1e-12);
}

// Eqs 12-15 through Sightline's frames agree with the plain rigid transform
// of a robot-frame point by the odometry pose.
TEST(FourSpot, MapPointFromOdometry_isTheRobotPoseApplied) {
  for (const Pose2D pose : {Pose2D{0, 0, 0}, Pose2D{1.5, -2.0, 0.7}, Pose2D{-3.0, 4.0, -2.6}, Pose2D{0.2, 0.1, M_PI}})
    for (const auto& [x, y] : std::vector<std::pair<double, double>>{{1.0, 0.0}, {2.0, 0.5}, {0.6, -0.8}}) {
      const Eigen::Vector2d m = mapPointFromOdometry(pose, x, y);
      const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
      EXPECT_NEAR(m.x(), pose.x_m + c * x - s * y, 1e-12) << pose.theta_rad << " " << x << "," << y;
      EXPECT_NEAR(m.y(), pose.y_m + s * x + c * y, 1e-12) << pose.theta_rad << " " << x << "," << y;
    }
}

TEST(SpotFinder, FindsASubpixelSpotAndSaysWhyWhenItCannot) {
  cv::Mat3b img = fsNoisyGrey(200, 150, 3);
  fsDrawSpot(img, 123.3, 77.8, 1.6);
  const SpotResult r = findSpot(img, cv::Rect(90, 50, 60, 60));
  ASSERT_TRUE(r.centre) << r.error;
  EXPECT_NEAR(r.centre->x(), 123.3, 0.1);
  EXPECT_NEAR(r.centre->y(), 77.8, 0.1);

  const SpotResult none = findSpot(fsNoisyGrey(200, 150, 4), cv::Rect(90, 50, 60, 60));
  EXPECT_FALSE(none.centre);
  EXPECT_NE(none.error.find("no spot"), std::string::npos) << none.error;

  cv::Mat3b two = fsNoisyGrey(200, 150, 5);
  fsDrawSpot(two, 100, 70, 1.5);
  fsDrawSpot(two, 130, 90, 1.5);
  const SpotResult amb = findSpot(two, cv::Rect(80, 50, 80, 60));
  EXPECT_FALSE(amb.centre);
  EXPECT_NE(amb.error.find("ambiguous"), std::string::npos) << amb.error;

  const SpotResult sat = findSpot(cv::Mat3b(150, 200, cv::Vec3b(255, 255, 255)), cv::Rect(0, 0, 200, 150));
  EXPECT_FALSE(sat.centre);
  EXPECT_NE(sat.error.find("saturated"), std::string::npos) << sat.error;

  EXPECT_NE(findSpot(img, cv::Rect(500, 500, 10, 10)).error.find("outside"), std::string::npos);
  EXPECT_NE(findSpot(cv::Mat3b(), cv::Rect(0, 0, 10, 10)).error.find("empty"), std::string::npos);
}

TEST(SpotFinder, TwoOfFourSpotsIsAClearFailure) {
  cv::Mat3b img = fsNoisyGrey(320, 240, 6);
  fsDrawSpot(img, 100, 180, 1.5);
  fsDrawSpot(img, 120, 100, 1.5);
  const std::array<cv::Rect, 4> rois = {cv::Rect(70, 150, 60, 60), cv::Rect(90, 70, 60, 60), cv::Rect(190, 150, 60, 60),
                                        cv::Rect(170, 70, 60, 60)};
  const FourSpotSearch s = findFourSpots(img, rois);
  EXPECT_FALSE(s.spots);
  EXPECT_NE(s.error.find("found 2 of 4"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("Ls3"), std::string::npos) << s.error;
  fsDrawSpot(img, 220, 180, 1.5);
  fsDrawSpot(img, 200, 100, 1.5);
  const FourSpotSearch all = findFourSpots(img, rois);
  ASSERT_TRUE(all.spots) << all.error;
  EXPECT_NEAR(all.spots->px[3].x(), 200, 0.15);
}

TEST(FourSpotGround, MatchesTheAnalyticModelInsideTheVisualDomainOnly) {
  CameraModel c = CameraModel::withFov(320, 240, 70, Mount{0.2, 22, 0, 0, 0.08, 0});
  c.dist = {-0.05, 0, 0, 0, 0};
  const auto model = makeGroundModel(c, "four_spot");
  ASSERT_EQ(model->kind(), "four_spot");
  const AnalyticGroundModel exact(c);
  int compared = 0;
  for (int v = 0; v < c.height; v += 7)
    for (int u = 0; u < c.width; u += 9) {
      const bool domain = v >= 0.4 * c.height + 1;
      if (std::abs(v - 0.4 * c.height) < 4) continue;  // the boundary is on undistorted rows
      EXPECT_EQ(model->seesFloor(u, v), domain && exact.seesFloor(u, v)) << u << "," << v;
      if (!model->seesFloor(u, v)) continue;
      const FloorPoint a = exact.floorAtPixel(u, v), b = model->floorAtPixel(u, v);
      EXPECT_NEAR(b.x_m, a.x_m, 2e-3 * a.range_m());
      EXPECT_NEAR(b.y_m, a.y_m, 2e-3 * a.range_m());
      const auto back = model->floorToPixel(b.x_m, b.y_m);
      ASSERT_TRUE(back);
      EXPECT_NEAR(back->x(), u, 0.05);
      EXPECT_NEAR(back->y(), v, 0.05);
      ++compared;
    }
  EXPECT_GT(compared, 300);
}

TEST(FourSpotGround, ACalibrationForAnotherImageSizeIsRefused) {
  const CameraModel c = CameraModel::withFov(320, 240, 70, Mount{0.2, 22, 0, 0, 0.08, 0});
  FourSpotCalibration cal = idealFourSpotCalibration(c);
  cal.width = 640;
  try {
    FourSpotGroundModel m(c, cal);
    FAIL() << "accepted a 640-wide calibration for a 320-wide camera";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("640x240"), std::string::npos) << e.what();
  }
  setFourSpotCalibration(std::make_shared<FourSpotCalibration>(cal));
  EXPECT_THROW(makeGroundModel(c, "four_spot"), std::invalid_argument);
  setFourSpotCalibration(nullptr);
  EXPECT_NO_THROW(makeGroundModel(c, "four_spot"));
}
