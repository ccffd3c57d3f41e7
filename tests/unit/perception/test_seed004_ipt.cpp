// Seed 004 (Bonin-Font & Ortiz): the inverse perspective transform and the
// IPT classifier on exact geometry.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/imgproc.hpp>

#include "sightline/perception/features/ipt.hpp"
#include "sightline/perception/features/ipt_detector.hpp"
#include "sightline/sim/world.hpp"

using namespace sightline;
using namespace sightline::features;

namespace {

CameraModel cam() { return sim::defaultSimCamera(); }  // distorted, offset mount

cv::Point2f pixelOfWorld(const CameraModel& c, const Pose2D& robot, const Eigen::Vector3d& pw) {
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(robot.theta_rad).toRotationMatrix();
  const Eigen::Vector2d xy = R.transpose() * (pw.head<2>() - Eigen::Vector2d(robot.x_m, robot.y_m));
  const auto px = c.projectRobot({xy.x(), xy.y(), pw.z()});
  EXPECT_TRUE(px.has_value());
  return px ? cv::Point2f(float(px->x()), float(px->y())) : cv::Point2f(-1, -1);
}

}  // namespace

TEST(Seed004Ipt, floorFromPixel_invertsProjection_atAnyRobotPose) {
  const CameraModel c = cam();
  const Pose2D robot{1.3, -0.4, 0.7};
  const CameraPose3D pose = cameraPoseFromRobot(c, robot);
  for (const Eigen::Vector2d& fwd : {Eigen::Vector2d(0.5, 0.0), Eigen::Vector2d(1.2, 0.3), Eigen::Vector2d(0.8, -0.4)}) {
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(robot.theta_rad).toRotationMatrix();
    const Eigen::Vector2d world = Eigen::Vector2d(robot.x_m, robot.y_m) + R * fwd;
    const cv::Point2f px = pixelOfWorld(c, robot, {world.x(), world.y(), 0.0});
    const auto back = floorFromPixel(c, pose, {px.x, px.y});
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR((*back - world).norm(), 0.0, 1e-6);
  }
  // A pixel well above the horizon has no floor point.
  EXPECT_FALSE(floorFromPixel(c, pose, {320.0, 2.0}).has_value());
}

TEST(Seed004Ipt, elevatedPoint_disagreementFollowsSimilarTriangles) {
  // Forward motion b, camera height H, a point at height h: its two floor
  // points are b * h / (H - h) apart.
  const CameraModel c = cam();
  const double H = c.mount.height_m, h = 0.08, b = 0.05;
  const Eigen::Vector3d p(1.0, 0.0, h);
  const Pose2D r0{0, 0, 0}, r1{b, 0, 0};
  const auto a = floorFromPixel(c, cameraPoseFromRobot(c, r0),
                                {pixelOfWorld(c, r0, p).x, pixelOfWorld(c, r0, p).y});
  const auto d = floorFromPixel(c, cameraPoseFromRobot(c, r1),
                                {pixelOfWorld(c, r1, p).x, pixelOfWorld(c, r1, p).y});
  ASSERT_TRUE(a && d);
  EXPECT_NEAR((*a - *d).norm(), b * h / (H - h), 2e-4);
}

TEST(Seed004Ipt, classifier_floorObstacleAboveAndBadMatch) {
  const CameraModel c = cam();
  const Pose2D r0{0, 0, 0}, r1{0.05, 0.0, 0.02};
  const std::vector<Eigen::Vector3d> pts = {
      {0.8, 0.1, 0.0},    // floor
      {1.4, -0.3, 0.0},   // floor, far
      {0.9, 0.0, 0.12},   // box face
      {2.0, 0.2, 0.6},    // above the camera: its ray misses the floor
      {0.7, -0.2, 0.0},   // floor, but matched to the wrong pixel below
  };
  std::vector<cv::Point2f> ref, cur;
  for (const auto& p : pts) {
    ref.push_back(pixelOfWorld(c, r0, p));
    cur.push_back(pixelOfWorld(c, r1, p));
  }
  cur[4].x += 15.0f;  // far off its epipolar line
  IptClassifier k;
  std::vector<ClassifiedFeature> out;
  IptClassifierParams params;
  k.classify(c, cameraPoseFromRobot(c, r0), cameraPoseFromRobot(c, r1), ref, cur, params, out);
  ASSERT_EQ(out.size(), pts.size());
  EXPECT_EQ(out[0].cls, FeatureClass::Floor);
  EXPECT_EQ(out[1].cls, FeatureClass::Floor);
  EXPECT_EQ(out[2].cls, FeatureClass::Obstacle) << out[2].disagreement_m;
  EXPECT_EQ(out[3].cls, FeatureClass::Above);
  EXPECT_EQ(out[4].cls, FeatureClass::Rejected);
  EXPECT_LT(out[0].disagreement_m, 1e-4);
  // With the epipolar gate off, the bad match is judged by the IPT and fails the floor test.
  params.epipolar_px = 0;
  k.classify(c, cameraPoseFromRobot(c, r0), cameraPoseFromRobot(c, r1), ref, cur, params, out);
  EXPECT_EQ(out[4].cls, FeatureClass::Obstacle);
}

TEST(Seed004Ipt, floorPoint_disagreementBelowBeta_underSmallOdometryAndTrackingNoise) {
  const CameraModel c = cam();
  std::mt19937 rng(3);
  std::normal_distribution<double> pos(0, 0.002), ang(0, 0.002), px(0, 0.3);
  IptClassifier k;
  std::vector<ClassifiedFeature> out;
  int n = 0, floorCalls = 0;
  double worst = 0;
  for (int trial = 0; trial < 80; ++trial) {
    // First half: odometry noise only (the disagreement itself must stay
    // under beta); second half: plus 0.3 px tracking noise (the classifier's
    // threshold allows for the pixel footprint far away).
    const double pxSigma = trial < 40 ? 0.0 : 1.0;
    const Pose2D r0{0, 0, 0}, r1{0.05, 0, 0};
    const Pose2D o1{r1.x_m + pos(rng), r1.y_m + pos(rng), r1.theta_rad + ang(rng)};  // noisy odometry
    std::vector<cv::Point2f> ref, cur;
    for (double x = 0.4; x <= 1.5; x += 0.1)
      for (double y = -0.3; y <= 0.3; y += 0.15) {
        const Eigen::Vector3d p(x, y, 0);
        ref.push_back(pixelOfWorld(c, r0, p) + float(pxSigma) * cv::Point2f(float(px(rng)), float(px(rng))));
        cur.push_back(pixelOfWorld(c, r1, p) + float(pxSigma) * cv::Point2f(float(px(rng)), float(px(rng))));
      }
    k.classify(c, cameraPoseFromRobot(c, r0), cameraPoseFromRobot(c, o1), ref, cur, {}, out);
    for (const auto& f : out) {
      if (f.cls == FeatureClass::Rejected) continue;
      ++n;
      floorCalls += f.cls == FeatureClass::Floor;
      // Within the ROI of seed 004 (1.5 m) the disagreement stays under beta.
      if (pxSigma == 0.0 && f.floorCur.norm() < 1.5) worst = std::max(worst, f.disagreement_m);
    }
  }
  ASSERT_GT(n, 2000);
  EXPECT_LT(worst, 0.02);
  EXPECT_GE(floorCalls, n * 99 / 100);
}

TEST(Seed004Ipt, chain_noPairWithoutMotionOrOdometry_evidenceIsZero) {
  const CameraModel c = cam();
  ParamTable t(IptDetector::params());
  ParamValues v(&t);
  const ChainParams p = chainParamsFrom(v);
  IptFeatureChain chain;
  cv::Mat gray(c.height, c.width, CV_8UC1);
  cv::randu(gray, 0, 255);
  cv::GaussianBlur(gray, gray, cv::Size(7, 7), 2);
  chain.process(gray, c, cameraPoseFromRobot(c, {}), p);
  EXPECT_EQ(chain.diagnostics().at("first_frame"), 1);
  for (int i = 0; i < 4; ++i) chain.process(gray, c, cameraPoseFromRobot(c, {0.002 * i, 0, 0}), p);
  EXPECT_FALSE(chain.hasPair());
  EXPECT_EQ(chain.diagnostics().at("no_motion"), 1);
  EXPECT_EQ(cv::countNonZero(chain.evidence()), 0);
  chain.process(gray, c, std::nullopt, p);
  EXPECT_EQ(chain.diagnostics().at("no_odometry"), 1);
  EXPECT_EQ(cv::countNonZero(chain.evidence()), 0);
  EXPECT_EQ(chain.diagnostics().at("no_pair"), 1);
}

TEST(Seed004Ipt, params_keysArePrefixedAndCiteSeed004) {
  const auto specs = IptDetector::params();
  ASSERT_FALSE(specs.empty());
  ParamTable t(specs);  // throws on duplicate keys
  for (const auto& s : specs) {
    EXPECT_EQ(s.key.rfind("ipt.", 0), 0u) << s.key;
    EXPECT_NE(s.group.find("seed 004"), std::string::npos);
  }
  ParamValues v(&t);
  EXPECT_DOUBLE_EQ(v.get("ipt.beta_m"), 0.02);
}
