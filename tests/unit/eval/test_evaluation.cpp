#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "sightline/eval/evaluation.hpp"

using namespace sightline;

namespace {
CameraModel testCamera() { return CameraModel::withFov(320, 240, 70, Mount{0.2, 25, 0, 0, 0, 0}); }
}  // namespace

TEST(Evaluation, perfectPrediction_scoresOne_andMissedObstacleIsCounted) {
  const CameraModel cam = testCamera();
  AnalyticGroundModel g(cam);
  cv::Mat gt(cam.height, cam.width, CV_8U, cv::Scalar(0));
  for (int u = 0; u < cam.width; ++u)
    for (int v = 0; v < g.horizonRow()[u] && v < cam.height; ++v) gt.at<uchar>(v, u) = 255;
  const int row = static_cast<int>(g.floorToPixel(1.0, 0)->y());
  cv::rectangle(gt, cv::Point(140, 0), cv::Point(180, row), cv::Scalar(255), cv::FILLED);
  std::vector<double> ranges(cam.width, NAN);
  for (int u = 140; u <= 180; ++u) ranges[u] = g.floorAtPixel(u, row).range_m();
  auto s = summarize(evaluateFrame(gt, gt, ranges, g, {}));
  EXPECT_DOUBLE_EQ(s.floorIoU, 1.0);
  EXPECT_DOUBLE_EQ(s.obstacleCalledFloorRate, 0.0);
  EXPECT_NEAR(s.medianRel, 0.0, 1e-9);
  EXPECT_GT(s.contacts, 30);
  // Predict all floor below the horizon: the block's pixels are "obstacle called floor".
  cv::Mat allFloor = gt.clone();
  cv::rectangle(allFloor, cv::Point(140, 0), cv::Point(180, row), cv::Scalar(0), cv::FILLED);
  s = summarize(evaluateFrame(allFloor, gt, ranges, g, {}));
  EXPECT_GT(s.obstacleCalledFloorRate, 0.5);
  EXPECT_LT(s.floorIoU, 1.0);
}
