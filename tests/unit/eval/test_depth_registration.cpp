// Registration of a raw depth image to its colour camera (report_steps.hpp),
// for the depth-derived labels of NYU Depth v2's raw frames.
#include <gtest/gtest.h>

#include <cmath>

#include "../../../core/src/eval/report_steps.hpp"

using namespace sightline;
using namespace sightline::report_detail;

namespace {
// A depth camera looking at a wall 2 m ahead with a pole 1 m ahead at x = -0.4 m
// (0.1 m wide), as the depth camera with intrinsics `k` sees it.
cv::Mat1f poleScene(const PinholeK& k, cv::Size size) {
  cv::Mat1f d(size, 2.0f);
  for (int v = 0; v < size.height; ++v)
    for (int u = 0; u < size.width; ++u) {
      const double x = (u - k.cx) / k.fx * 1.0;  // where the ray is at z = 1 m
      if (x > -0.45 && x < -0.35) d(v, u) = 1.0f;
    }
  return d;
}

// Columns of row `v` with depth below 1.5 m: the pole, as [first, last].
std::pair<int, int> poleColumns(const cv::Mat1f& d, int v) {
  int a = -1, b = -1;
  for (int u = 0; u < d.cols; ++u)
    if (d(v, u) > 0 && d(v, u) < 1.5f) {
      if (a < 0) a = u;
      b = u;
    }
  return {a, b};
}
}  // namespace

TEST(DepthRegistration, movesThePoleToWhereTheColourCameraSeesIt) {
  const cv::Size size(640, 480);
  const PinholeK dk = nyuDepthK(), ck = nyuColourK();
  cv::Matx33d R = cv::Matx33d::eye();
  const cv::Vec3d t(-0.025, 0, 0);  // the colour camera 2.5 cm to the depth camera's +x
  const cv::Mat1f reg = registerDepthToColour(poleScene(dk, size), dk, ck, R, t, size);
  ASSERT_EQ(reg.size(), size);
  // In the colour camera the pole spans x = -0.475 .. -0.375 m at z = 1 m.
  const auto [a, b] = poleColumns(reg, 240);
  ASSERT_GE(a, 0);
  EXPECT_NEAR(a, ck.cx + ck.fx * -0.475, 1.5);
  EXPECT_NEAR(b, ck.cx + ck.fx * -0.375, 1.5);
  // Unregistered, the pole would sit ~25 px farther out: the test is not trivially met.
  const auto [ra, rb] = poleColumns(poleScene(dk, size), 240);
  EXPECT_GT(std::abs(ra - a), 15);
  (void)rb;
  // The wall keeps its depth (a pure translation along x leaves z alone).
  EXPECT_NEAR(reg(240, 400), 2.0f, 1e-4f);
}

TEST(DepthRegistration, theNearerSurfaceWinsAndUncoveredPixelsAreMissing) {
  const cv::Size size(64, 48);
  const PinholeK k{50, 50, 31.5, 23.5};
  cv::Mat1f d(size, 0.0f);
  d(20, 30) = 3.0f;
  d(20, 31) = 1.0f;
  // A colour camera shifted so that both depth pixels land on one colour pixel is
  // hard to set up exactly; instead: a zoomed-out colour camera (f 25) squeezes
  // neighbouring depth pixels together.
  const cv::Mat1f reg = registerDepthToColour(d, k, {25, 25, 31.5, 23.5}, cv::Matx33d::eye(), {0, 0, 0}, size);
  ASSERT_EQ(reg.size(), size);
  EXPECT_EQ(cv::countNonZero(reg), 1);
  double mn, mx;
  cv::minMaxLoc(reg, &mn, &mx);
  EXPECT_FLOAT_EQ(static_cast<float>(mx), 1.0f);
}

TEST(DepthRegistration, badInputGivesAnEmptyImage) {
  const PinholeK k{500, 500, 320, 240};
  EXPECT_TRUE(registerDepthToColour(cv::Mat1f(), k, k, cv::Matx33d::eye(), {0, 0, 0}, {640, 480}).empty());
  EXPECT_TRUE(registerDepthToColour(cv::Mat1f(4, 4, 1.0f), k, k, cv::Matx33d::eye(), {0, 0, 0}, {0, 0}).empty());
  EXPECT_TRUE(
      registerDepthToColour(cv::Mat1f(4, 4, 1.0f), {0, 500, 2, 2}, k, cv::Matx33d::eye(), {0, 0, 0}, {4, 4}).empty());
}

TEST(DepthRegistration, nyuCalibrationIsAnAlmostPureBaseline) {
  cv::Matx33d R;
  cv::Vec3d t;
  nyuDepthToColour(R, t);
  // A rotation (orthonormal, det 1) within half a degree of the identity...
  const cv::Matx33d I = R * R.t();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(I(i, j), i == j ? 1.0 : 0.0, 1e-6);
  EXPECT_NEAR(cv::determinant(R), 1.0, 1e-6);
  EXPECT_GT((R(0, 0) + R(1, 1) + R(2, 2) - 1) / 2, std::cos(0.5 * M_PI / 180));
  // ... and the Kinect's 2.5 cm between the two cameras.
  EXPECT_NEAR(cv::norm(t), 0.025, 0.001);
}
