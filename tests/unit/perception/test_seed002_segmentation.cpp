// Seed 002 sec. III-C: two-scan colour region segmentation (eq. 11) and border pixels.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "sightline/perception/two_frame/region_segmentation.hpp"

using namespace sightline::two_frame;

TEST(Seed002Segmentation, PatchesBecomeRegionsWithBordersBetweenThem) {
  cv::Mat3b img(60, 90, cv::Vec3b(100, 100, 100));
  img(cv::Rect(30, 0, 30, 60)).setTo(cv::Vec3b(100, 100, 160));  // differs in R only, by 60
  img(cv::Rect(60, 0, 30, 60)).setTo(cv::Vec3b(108, 100, 100));  // differs from the first in B by 8 < E
  cv::RNG rng(2);
  for (int v = 0; v < img.rows; ++v)  // small noise, well below E
    for (int u = 0; u < img.cols; ++u)
      for (int c = 0; c < 3; ++c) img(v, u)[c] = cv::saturate_cast<uchar>(img(v, u)[c] + rng.uniform(-2, 3));
  RegionSegmenter seg;
  Segmentation out;
  seg.segment(img, 20, out);
  // The third patch is within E of the first but not adjacent to it: 3 regions.
  ASSERT_EQ(out.count, 3);
  EXPECT_EQ(out.area[0] + out.area[1] + out.area[2], 60 * 90);  // eq. 9: a partition
  EXPECT_NE(out.labels(10, 10), out.labels(10, 40));
  EXPECT_NE(out.labels(10, 40), out.labels(10, 70));
  EXPECT_NEAR(out.meanBgr[static_cast<size_t>(out.labels(10, 40))][2], 160, 1.0);
  // Borders: the two columns either side of each patch boundary, nothing inside.
  EXPECT_EQ(out.border(20, 29), 255);
  EXPECT_EQ(out.border(20, 30), 255);
  EXPECT_EQ(out.border(20, 59), 255);
  EXPECT_EQ(out.border(20, 60), 255);
  EXPECT_EQ(out.border(20, 10), 0);
  EXPECT_EQ(out.border(0, 10), 0);  // the image edge is not a border
  EXPECT_EQ(cv::countNonZero(out.border), 4 * 60);
  // With E above every difference the image is one region.
  seg.segment(img, 70, out);
  EXPECT_EQ(out.count, 1);
  EXPECT_EQ(cv::countNonZero(out.border), 0);
  // Bad input is refused with a message, not a crash.
  EXPECT_THROW(seg.segment(cv::Mat1b(4, 4), 20, out), std::invalid_argument);
}
