// clampedLutSum3 (AVX2 gathers where the machine has them) against the plain loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "sightline/perception/lut_sum.hpp"

using namespace sightline;

TEST(LutSum, equalsThePlainLoopBitForBit_onEverySize) {
  cv::RNG rng(17);
  float t[3][256];
  for (auto& row : t)
    for (float& x : row) x = rng.uniform(-0.8f, 0.9f);  // sums below 0, inside [0,1] and above 1
  t[1][7] = -0.0f;
  for (const cv::Size s : {cv::Size(640, 480), cv::Size(1, 1), cv::Size(9, 3), cv::Size(10, 2), cv::Size(17, 5),
                           cv::Size(33, 7)}) {
    cv::Mat img(s, CV_8UC3);
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    cv::Mat1f mine;
    clampedLutSum3(img, t, mine);
    int differ = 0, clampedLow = 0, clampedHigh = 0;
    for (int v = 0; v < s.height; ++v)
      for (int u = 0; u < s.width; ++u) {
        const cv::Vec3b p = img.at<cv::Vec3b>(v, u);
        const float want = std::min(1.0f, std::max(0.0f, t[0][p[0]] + t[1][p[1]] + t[2][p[2]]));
        differ += std::memcmp(&want, &mine(v, u), sizeof want) != 0;
        clampedLow += want == 0.0f;
        clampedHigh += want == 1.0f;
      }
    EXPECT_EQ(differ, 0) << s << (lutSumUsesAvx2() ? " (AVX2)" : " (plain)");
    if (s.area() > 1000) {
      EXPECT_GT(clampedLow, 0);  // both clamps exercised
      EXPECT_GT(clampedHigh, 0);
    }
  }
  // A view into a wider image: rows with a stride, and the last pixels of the buffer.
  cv::Mat big(20, 50, CV_8UC3);
  rng.fill(big, cv::RNG::UNIFORM, 0, 256);
  const cv::Mat roi = big(cv::Rect(37, 11, 13, 9));
  cv::Mat1f mine;
  clampedLutSum3(roi, t, mine);
  const cv::Vec3b p = roi.at<cv::Vec3b>(8, 12);
  EXPECT_EQ(mine(8, 12), std::min(1.0f, std::max(0.0f, t[0][p[0]] + t[1][p[1]] + t[2][p[2]])));
}
