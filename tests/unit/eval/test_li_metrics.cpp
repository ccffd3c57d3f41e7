// Li et al.'s error metrics (seed 001 eqs 23, 24) in the contact evaluation.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "sightline/eval/evaluation.hpp"

using namespace sightline;

namespace {
// A wide block whose base is one image row, and each column's true contact range.
struct BlockScene {
  CameraModel cam = CameraModel::withFov(320, 240, 70, Mount{0.2, 25, 0, 0, 0, 0});
  AnalyticGroundModel g{cam};
  cv::Mat gt;
  int row = 0;
  BlockScene() {
    gt = cv::Mat(cam.height, cam.width, CV_8U, cv::Scalar(0));
    for (int u = 0; u < cam.width; ++u)
      for (int v = 0; v < g.horizonRow()[u] && v < cam.height; ++v) gt.at<uchar>(v, u) = 255;
    row = static_cast<int>(g.floorToPixel(1.0, 0)->y());
    cv::rectangle(gt, cv::Point(20, 0), cv::Point(300, row), cv::Scalar(255), cv::FILLED);
  }
  std::vector<double> ranges(double scale) const {
    std::vector<double> r(cam.width, NAN);
    for (int u = 20; u <= 300; ++u) r[u] = scale * g.floorAtPixel(u, row).range_m();
    return r;
  }
};
}  // namespace

TEST(LiMetrics, exactContacts_haveNoError_andAllAreUnderFivePercent) {
  const BlockScene s;
  const EvalSummary e = summarize(evaluateFrame(s.gt, s.gt, s.ranges(1.0), s.g, {}));
  ASSERT_GT(e.contacts, 200);
  EXPECT_LT(e.liEq23Median_cm, 0.01);
  EXPECT_LT(e.liEq24P90, 0.005);  // within a pixel row of the same column
  EXPECT_DOUBLE_EQ(e.liEq24Under5, 1.0);
}

TEST(LiMetrics, contactsTenPercentFar_giveEq23InCm_andEq24NearTenPercent) {
  const BlockScene s;
  const EvalCounts c = evaluateFrame(s.gt, s.gt, s.ranges(1.1), s.g, {});
  const EvalSummary e = summarize(c);
  ASSERT_EQ(c.positionRel.size(), c.rangeAbs_m.size());
  // Eq 23 is the range difference in cm: a tenth of ~1-1.6 m.
  EXPECT_GT(e.liEq23Median_cm, 9.0);
  EXPECT_LT(e.liEq23Median_cm, 17.0);
  EXPECT_NEAR(e.liEq23Median_cm, 100 * e.medianAbs_m, 1e-9);
  // Eq 24: the predicted point lies on the same column 10 % farther: ~10 %
  // (up to a pixel row's step, ~2 % of the range here, from the eq 23 share).
  EXPECT_NEAR(e.liEq24Median, 0.10, 0.01);
  int far = 0;
  for (size_t i = 0; i < c.positionRel.size(); ++i) far += std::abs(c.positionRel[i] - c.rangeRel[i]) > 0.02;
  EXPECT_EQ(far, 0);
  EXPECT_DOUBLE_EQ(e.liEq24Under5, 0.0);
  const std::string js = summaryToJson(e);
  EXPECT_NE(js.find("\"li_eq24_median\""), std::string::npos) << js;
}
