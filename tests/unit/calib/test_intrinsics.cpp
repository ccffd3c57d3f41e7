// Intrinsic calibration: synthetic renders with a known camera (always run) and
// OpenCV's published left01..14 views (run when Debian's opencv-doc is installed).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "board_render.hpp"
#include "sightline/calib/intrinsics.hpp"

namespace sightline::calib {
namespace {
using test::BoardRenderer;
using test::calibrationPoses;
using test::renderPose;

TEST(Intrinsics, syntheticRenders_recoverTheCamera) {
  const CameraModel truth = test::intrinsicsTestCamera();
  const BoardSpec board{9, 6, 0.025};
  const BoardRenderer r(truth);
  IntrinsicsCalibrator cal(board);
  for (size_t i = 0; i < calibrationPoses().size(); ++i) {
    const auto& v = cal.addView("view" + std::to_string(i), renderPose(r, board, calibrationPoses()[i]));
    EXPECT_EQ(v.verdict, ViewVerdict::Kept) << v.name << ": " << toString(v.verdict) << " edge " << v.edgeWidth_px;
  }
  IntrinsicsResult res;
  std::string err;
  ASSERT_TRUE(cal.calibrate("synthetic", res, err)) << err;
  EXPECT_NEAR(res.camera.fx, truth.fx, 0.005 * truth.fx);
  EXPECT_NEAR(res.camera.fy, truth.fy, 0.005 * truth.fy);
  EXPECT_NEAR(res.camera.cx, truth.cx, 2.0);
  EXPECT_NEAR(res.camera.cy, truth.cy, 2.0);
  EXPECT_NEAR(res.camera.dist[0], truth.dist[0], 0.03);
  EXPECT_LT(res.rms_px, 0.2);
  EXPECT_EQ(res.viewRms_px.size(), calibrationPoses().size());
  const Coverage c = cal.coverage();
  EXPECT_GT(c.skew, 0.3);
  EXPECT_GT(c.x, 0.3);
}

TEST(Intrinsics, blurredDuplicateAndEmptyViews_areRefusedWithTheReason) {
  const BoardSpec board{9, 6, 0.025};
  const BoardRenderer r(test::intrinsicsTestCamera());
  IntrinsicsCalibrator cal(board);
  const cv::Mat sharp = renderPose(r, board, calibrationPoses()[1]);
  EXPECT_EQ(cal.addView("sharp", sharp).verdict, ViewVerdict::Kept);
  EXPECT_EQ(cal.addView("again", sharp).verdict, ViewVerdict::Duplicate);
  cv::Mat blurred;
  cv::GaussianBlur(renderPose(r, board, calibrationPoses()[3]), blurred, {0, 0}, 3.0);
  const auto& b = cal.addView("blurred", blurred);
  EXPECT_EQ(b.verdict, ViewVerdict::Blurred) << "edge width " << b.edgeWidth_px;
  EXPECT_EQ(cal.addView("grey", cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(128))).verdict, ViewVerdict::NoBoard);
  EXPECT_EQ(cal.addView("small", cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(128))).verdict, ViewVerdict::WrongSize);
  EXPECT_EQ(cal.keptCount(), 1);
  IntrinsicsResult res;
  std::string err;
  EXPECT_FALSE(cal.calibrate("x", res, err));
  EXPECT_NE(err.find("only 1 usable board view"), std::string::npos) << err;
}

TEST(Intrinsics, boardSpec_parsesAndNamesWhatIsWrong) {
  std::string err;
  const auto b = parseBoardSpec("chessboard:9x6:0.025", err);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->cols, 9);
  EXPECT_EQ(b->rows, 6);
  EXPECT_DOUBLE_EQ(b->square_m, 0.025);
  EXPECT_FALSE(parseBoardSpec("chessboard:9x6", err));
  EXPECT_NE(err.find("COLSxROWS"), std::string::npos);
  EXPECT_FALSE(parseBoardSpec("chessboard:2x6:0.025", err));
  EXPECT_FALSE(parseBoardSpec("chessboard:9x6:25", err));
  EXPECT_NE(err.find("metres"), std::string::npos);
}

// OpenCV's sample views (Debian opencv-doc) and its published calibration of
// them (left_intrinsics.yml: fx = fy = 535.92, cx 342.28, cy 235.57, RMS 0.39;
// fitted with a fixed aspect ratio, which we do not impose).
TEST(Intrinsics, opencvSampleViews_matchThePublishedCalibration) {
  const std::filesystem::path dir = SIGHTLINE_OPENCV_SAMPLES_DIR;
  if (!std::filesystem::exists(dir / "left01.jpg"))
    GTEST_SKIP() << "OpenCV sample views not found in " << dir << " (install Debian's opencv-doc)";
  IntrinsicsCalibrator cal({9, 6, 0.025});
  for (int i = 1; i <= 14; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "left%02d.jpg", i);
    if (!std::filesystem::exists(dir / name)) continue;  // the package ships no left10
    const auto& v = cal.addView(name, cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE));
    std::printf("[ view     ] %s: %s, edge width %.2f px\n", name, toString(v.verdict), v.edgeWidth_px);
  }
  EXPECT_GE(cal.keptCount(), 11);
  IntrinsicsResult res;
  std::string err;
  ASSERT_TRUE(cal.calibrate("left", res, err)) << err;
  EXPECT_NEAR(res.camera.fx, 535.916, 0.01 * 535.916);
  EXPECT_NEAR(res.camera.fy, 535.916, 0.01 * 535.916);
  EXPECT_NEAR(res.camera.cx, 342.283, 3.0);
  EXPECT_NEAR(res.camera.cy, 235.571, 3.0);
  EXPECT_LE(res.rms_px, 0.5);
  std::printf("[ figures  ] %d views kept: fx %.2f fy %.2f cx %.2f cy %.2f rms %.3f px\n", cal.keptCount(),
              res.camera.fx, res.camera.fy, res.camera.cx, res.camera.cy, res.rms_px);
}

}  // namespace
}  // namespace sightline::calib
