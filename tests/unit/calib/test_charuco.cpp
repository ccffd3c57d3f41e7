// ChArUco boards for intrinsic calibration: the spec string, detection of a
// drawn board (whole and in part), and calibration from synthetic views that
// recovers a known camera.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "board_render.hpp"
#include "sightline/calib/intrinsics.hpp"

namespace sightline::calib {
namespace {

BoardSpec charucoBoard() {
  std::string err;
  auto b = parseBoardSpec("charuco:8x6:0.03:0.022:DICT_4X4_50", err, BoardKinds::Any);
  EXPECT_TRUE(b) << err;
  return b.value_or(BoardSpec{});
}

TEST(Charuco, spec_parsesSquaresSizesAndDictionary) {
  const BoardSpec b = charucoBoard();
  EXPECT_EQ(b.kind, BoardKind::Charuco);
  EXPECT_EQ(b.cols, 8);
  EXPECT_EQ(b.rows, 6);
  EXPECT_DOUBLE_EQ(b.square_m, 0.03);
  EXPECT_DOUBLE_EQ(b.marker_m, 0.022);
  EXPECT_EQ(b.patternSize(), cv::Size(7, 5));
  EXPECT_EQ(b.objectPoints().size(), 35u);
  std::string err;
  const auto lower = parseBoardSpec("charuco:5x7:0.04:0.03:4x4_250", err, BoardKinds::Any);
  ASSERT_TRUE(lower) << err;
  EXPECT_NE(lower->dictionary, b.dictionary);
}

// Each bad spec: refused, with one line that names the problem.
TEST(Charuco, badSpecs_giveAOneLineMessageNamingTheProblem) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"charuco:8x6:0.03:0.022:DICT_9X9_50", "unknown ArUco dictionary 'DICT_9X9_50'"},
      {"charuco:8x6:0.03:0.03:DICT_4X4_50", "must be smaller than the square"},
      {"charuco:8x6:0.03:0.04:DICT_4X4_50", "must be smaller than the square"},
      {"charuco:8x6:0:0.02:DICT_4X4_50", "square size"},
      {"charuco:8x6:0.03:0:DICT_4X4_50", "marker size must be greater than zero"},
      {"charuco:0x6:0.03:0.02:DICT_4X4_50", "3..50 squares"},
      {"charuco:8x6:0.03:DICT_4X4_50", "is not charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT"},
      {"charuco:20x20:0.03:0.02:DICT_4X4_50", "needs 200 markers but DICT_4X4_50 has only 50"},
      {"circles:8x6:0.03", "neither chessboard"},
  };
  for (const auto& [spec, expected] : cases) {
    std::string err;
    EXPECT_FALSE(parseBoardSpec(spec, err, BoardKinds::Any)) << spec;
    EXPECT_NE(err.find(expected), std::string::npos) << spec << " -> " << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  }
  std::string err;  // the mount and the lookup table take a chessboard only
  EXPECT_FALSE(parseBoardSpec("charuco:8x6:0.03:0.022:DICT_4X4_50", err));
  EXPECT_NE(err.find("intrinsics only"), std::string::npos) << err;
}

TEST(Charuco, drawnBoard_isFoundWholeWithItsIds) {
  const BoardSpec b = charucoBoard();
  const cv::Mat picture = drawBoard(b, 50);
  EXPECT_EQ(picture.size(), cv::Size(10 * 50, 8 * 50));
  const auto d = detectBoard(picture, b);
  ASSERT_TRUE(d);
  EXPECT_TRUE(d->complete(b));
  // Inner corner (i, j) of the picture is at two squares in plus (i, j) squares
  // (a wrong id would be a square, 50 px, off; a crisp unblurred edge biases
  // the sub-pixel refinement by under a pixel).
  for (size_t k = 0; k < d->ids.size(); ++k) {
    const int i = d->ids[k] % 7, j = d->ids[k] / 7;
    EXPECT_NEAR(d->corners[k].x, 100 + 50 * i - 0.5, 1.0) << "id " << d->ids[k];
    EXPECT_NEAR(d->corners[k].y, 100 + 50 * j - 0.5, 1.0) << "id " << d->ids[k];
  }
  EXPECT_FALSE(detectBoard(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), b));
}

TEST(Charuco, partialView_isKeptAndItsGridExtendsToTheMissingCorners) {
  const BoardSpec b = charucoBoard();
  const CameraModel cam = test::intrinsicsTestCamera();
  const test::BoardRenderer r(cam);
  // The board's centre well to the right: its right part falls outside the image.
  const cv::Mat img = test::renderPose(r, b, {0, 10, 0.25, 0, 0.45});
  const auto d = detectBoard(img, b);
  ASSERT_TRUE(d);
  EXPECT_FALSE(d->complete(b));
  EXPECT_GE(d->ids.size(), 8u);
  const std::vector<cv::Point2f> grid = fullGridCorners(*d, b);
  ASSERT_EQ(grid.size(), 35u);
  for (size_t k = 0; k < d->ids.size(); ++k)  // the found ones stay (near) where they were found
    EXPECT_LT(cv::norm(grid[static_cast<size_t>(d->ids[k])] - d->corners[k]), 3.0) << "id " << d->ids[k];
  EXPECT_GT(grid.back().x, static_cast<float>(cam.width));  // the last column lies beyond the image
  IntrinsicsCalibrator cal(b);
  EXPECT_EQ(cal.addView("partial", img).verdict, ViewVerdict::Kept);
}

TEST(Charuco, syntheticViews_recoverTheCamera) {
  const BoardSpec b = charucoBoard();
  const CameraModel truth = test::intrinsicsTestCamera();
  const test::BoardRenderer r(truth);
  IntrinsicsCalibrator cal(b);
  std::vector<test::BoardPose> poses = test::calibrationPoses();
  poses.push_back({0, 10, 0.25, 0, 0.45});  // in part outside the image
  size_t partial = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    const auto& v = cal.addView("view" + std::to_string(i), test::renderPose(r, b, poses[i]));
    EXPECT_EQ(v.verdict, ViewVerdict::Kept) << v.name << ": " << toString(v.verdict) << " edge " << v.edgeWidth_px;
    partial += v.ids.size() < 35u;
  }
  EXPECT_GE(partial, 1u);
  IntrinsicsResult res;
  std::string err;
  ASSERT_TRUE(cal.calibrate("charuco", res, err)) << err;
  EXPECT_NEAR(res.camera.fx, truth.fx, 0.005 * truth.fx);
  EXPECT_NEAR(res.camera.fy, truth.fy, 0.005 * truth.fy);
  EXPECT_NEAR(res.camera.cx, truth.cx, 2.0);
  EXPECT_NEAR(res.camera.cy, truth.cy, 2.0);
  EXPECT_NEAR(res.camera.dist[0], truth.dist[0], 0.03);
  EXPECT_LT(res.rms_px, 0.3);
  std::printf("[ figures  ] ChArUco, %d views: fx %.2f fy %.2f cx %.2f cy %.2f k1 %.4f rms %.3f px\n",
              cal.keptCount(), res.camera.fx, res.camera.fy, res.camera.cx, res.camera.cy, res.camera.dist[0],
              res.rms_px);
}

TEST(Charuco, blurredAndDuplicateViews_areRefused) {
  const BoardSpec b = charucoBoard();
  const test::BoardRenderer r(test::intrinsicsTestCamera());
  IntrinsicsCalibrator cal(b);
  const cv::Mat sharp = test::renderPose(r, b, test::calibrationPoses()[1]);
  EXPECT_EQ(cal.addView("sharp", sharp).verdict, ViewVerdict::Kept);
  EXPECT_EQ(cal.addView("again", sharp).verdict, ViewVerdict::Duplicate);
  cv::Mat blurred;
  cv::GaussianBlur(test::renderPose(r, b, test::calibrationPoses()[3]), blurred, {0, 0}, 3.0);
  const auto& v = cal.addView("blurred", blurred);
  EXPECT_TRUE(v.verdict == ViewVerdict::Blurred || v.verdict == ViewVerdict::NoBoard)
      << toString(v.verdict) << " edge " << v.edgeWidth_px;
}

}  // namespace
}  // namespace sightline::calib
