// The connected-floor check's SIMD kernels against the plain loops they replace.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "sightline/perception/mask_kernels.hpp"

using namespace sightline;

namespace {

const cv::Size kSizes[] = {{640, 480}, {37, 53}, {1, 1}, {33, 17}, {64, 2}, {96, 33}, {2, 7}};

// Values around the threshold, the threshold itself, NaN and both zeros.
cv::Mat1f evidence(cv::Size s, cv::RNG& rng) {
  cv::Mat1f m(s);
  const float specials[] = {0.5f, NAN, -0.0f, 0.0f, 1.0f, 0.4999999f};
  for (int v = 0; v < s.height; ++v)
    for (int u = 0; u < s.width; ++u)
      m(v, u) = rng.uniform(0, 8) == 0 ? specials[rng.uniform(0, 6)] : rng.uniform(0.0f, 1.0f);
  return m;
}

cv::Mat1b referencePool(const cv::Mat1f& e, float thr) {
  const int W = e.cols, H = e.rows;
  cv::Mat1b d((H + 1) / 2, (W + 1) / 2);
  for (int v2 = 0; v2 < d.rows; ++v2)
    for (int u2 = 0; u2 < d.cols; ++u2) {
      const int u = 2 * u2, un = std::min(u + 1, W - 1), v = 2 * v2, vn = std::min(v + 1, H - 1);
      const float m = std::max(std::max(e(v, u), e(v, un)), std::max(e(vn, u), e(vn, un)));
      d(v2, u2) = m >= thr ? 255 : 0;
    }
  return d;
}

bool sameBits(const cv::Mat1f& a, const cv::Mat1f& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](float x, float y) {
           return std::memcmp(&x, &y, sizeof x) == 0;
         });
}

}  // namespace

TEST(MaskKernels, maxPoolAtLeast2x2_equalsThePlainLoop_onEverySize) {
  cv::RNG rng(5);
  for (const cv::Size s : kSizes) {
    const cv::Mat1f e = evidence(s, rng);
    cv::Mat1b mine;
    maxPoolAtLeast2x2(e, 0.5f, mine);
    const cv::Mat1b want = referencePool(e, 0.5f);
    ASSERT_EQ(mine.size(), want.size()) << s;
    EXPECT_EQ(cv::norm(mine, want, cv::NORM_INF), 0) << s;
    if (s.area() > 100) {
      EXPECT_GT(cv::countNonZero(want), 0) << s;  // the test has work to do
    }
  }
  // A view with a stride.
  const cv::Mat1f big = evidence({80, 60}, rng);
  cv::Mat1b mine;
  maxPoolAtLeast2x2(big(cv::Rect(3, 1, 70, 51)), 0.5f, mine);
  EXPECT_EQ(cv::norm(mine, referencePool(big(cv::Rect(3, 1, 70, 51)), 0.5f), cv::NORM_INF), 0);
}

TEST(MaskKernels, raiseUnreachedFloor_equalsThePlainLoop_andCountsWhatItSet) {
  cv::RNG rng(9);
  for (const cv::Size s : kSizes) {
    const cv::Size half((s.width + 1) / 2, (s.height + 1) / 2);
    cv::Mat1b floor(half), reached(half);
    rng.fill(floor, cv::RNG::UNIFORM, 0, 2);
    rng.fill(reached, cv::RNG::UNIFORM, 0, 2);
    floor *= 255;
    reached = reached.mul(floor);  // reached within the floor, values 0/255
    if (half.height > 2) reached.row(1).setTo(0);  // a half row with nothing reached
    if (half.height > 3) floor.row(2).setTo(0);    // and one with no floor
    const cv::Mat1f e = evidence(s, rng);
    cv::Mat1f mine = e.clone(), want = e.clone();
    const int n = raiseUnreachedFloor(floor, reached, 0.5f, mine);
    int wantN = 0;
    for (int v = 0; v < s.height; ++v)
      for (int u = 0; u < s.width; ++u) {
        const int h = std::min(v / 2, half.height - 1), k = std::min(u / 2, half.width - 1);
        if (floor(h, k) && !reached(h, k) && want(v, u) < 0.5f) {
          want(v, u) = 1.0f;
          ++wantN;
        }
      }
    EXPECT_TRUE(sameBits(mine, want)) << s;
    EXPECT_EQ(n, wantN) << s;
  }
  // Half masks that do not cover the map (odd sizes): the last half row and column serve the rest.
  cv::Mat1b floor(3, 3, uchar(255)), reached(3, 3, uchar(0));
  cv::Mat1f e(9, 9, 0.0f);
  EXPECT_EQ(raiseUnreachedFloor(floor, reached, 0.5f, e), 81);
  EXPECT_EQ(cv::countNonZero(e == 1.0f), 81);
}

TEST(MaskKernels, changedPixels_equalsAbsdiffThresholdConvert_forEveryThreshold) {
  cv::RNG rng(13);
  for (const cv::Size s : kSizes) {
    cv::Mat1b a(s), b(s);
    rng.fill(a, cv::RNG::UNIFORM, 0, 256);
    b = a.clone();
    cv::Mat1b noise(s);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 60);
    cv::add(b, noise, b);  // differences of every size up to 59, and saturated ones
    for (const double t : {-3.0, 0.0, 0.5, 25.0, 25.7, 58.0, 254.0, 255.0, 300.0}) {
      cv::Mat1b d;
      cv::absdiff(a, b, d);
      cv::threshold(d, d, t, 255, cv::THRESH_BINARY);
      cv::Mat1f want, mine;
      d.convertTo(want, CV_32F, 1.0 / 255.0);
      const int n = changedPixels(a, b, t, mine);
      EXPECT_TRUE(sameBits(mine, want)) << s << " t " << t;
      EXPECT_EQ(n, cv::countNonZero(d)) << s << " t " << t;
    }
  }
}
