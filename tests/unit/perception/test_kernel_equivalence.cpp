// The perception kernels that replace OpenCV calls give OpenCV's pixels to the
// bit (edge_kernels.hpp, safe_region_check.hpp), and maxPoolAtLeast2x2 its
// scalar definition: a few hundred random images each, fixed seeds, odd and
// tiny sizes, a view with a stride. Each reference is the OpenCV call itself
// (for maxPoolAtLeast2x2, the definition written out here),
// so a kernel that drifts fails here; the first differing case is reported.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "../../../core/src/perception/edge_kernels.hpp"
#include "../../../core/src/perception/safe_region_check.hpp"
#include "sightline/perception/mask_kernels.hpp"

using namespace sightline;

namespace {

// Sizes where the vector loops (8, 16, 32 lanes) and their tails all run, and
// the degenerate ones.
const cv::Size kTiny[] = {{1, 1}, {2, 1}, {1, 2}, {2, 2}, {3, 3}, {4, 4}, {5, 2}, {1, 9},
                          {15, 3}, {16, 4}, {17, 5}, {31, 2}, {32, 6}, {33, 7}, {64, 4}, {65, 3}};

// "" when want (the reference, 8-bit) and got are equal (size, type and every
// pixel), else where they differ first.
std::string firstDifference(const cv::Mat& want, const cv::Mat& got, const char* reference = "OpenCV") {
  std::ostringstream o;
  if (want.size() != got.size() || want.type() != got.type()) {
    o << "size/type " << want.size() << "/" << want.type() << " vs " << got.size() << "/" << got.type();
    return o.str();
  }
  for (int v = 0; v < want.rows; ++v)
    for (int u = 0; u < want.cols; ++u)
      if (want.at<uchar>(v, u) != got.at<uchar>(v, u)) {
        o << "pixel (u " << u << ", v " << v << "): " << reference << " " << int(want.at<uchar>(v, u)) << ", ours "
          << int(got.at<uchar>(v, u)) << "; " << cv::countNonZero(want != got) << " pixels differ";
        return o.str();
      }
  return {};
}

std::string describe(int it, cv::Size s) {
  std::ostringstream o;
  o << "case " << it << ", " << s.width << "x" << s.height;
  return o.str();
}

// Uniform noise, or a flat-ish background with rectangles (outlined or
// filled), optionally blurred: gradients of every size and direction.
cv::Mat1b scene(cv::Size s, int kind, cv::RNG& rng) {
  cv::Mat1b g(s);
  if (kind == 0) {
    rng.fill(g, cv::RNG::UNIFORM, 0, 256);
    return g;
  }
  rng.fill(g, cv::RNG::UNIFORM, 90, 91 + rng.uniform(0, 40));
  for (int k = 0; k < 10; ++k)
    cv::rectangle(g, {rng.uniform(0, s.width), rng.uniform(0, s.height)},
                  {rng.uniform(0, s.width), rng.uniform(0, s.height)}, rng.uniform(0, 256),
                  kind == 3 ? -1 : rng.uniform(1, 4));
  if (kind == 2) cv::GaussianBlur(g, g, {5, 5}, 0);
  return g;
}

cv::Size randomSize(cv::RNG& rng, int it, int maxW, int maxH, int wideFactor) {
  if (it < static_cast<int>(std::size(kTiny))) return kTiny[it];
  return {1 + rng.uniform(0, maxW) * (it % 3 == 0 ? wideFactor : 1), 1 + rng.uniform(0, maxH)};
}

}  // namespace

TEST(KernelEquivalence, cannyL1_equalsCvCannyL1Aperture3) {
  cv::RNG rng(5);
  CannyScratch scratch;  // kept across cases, as the detector keeps it across frames
  int withEdges = 0;
  for (int it = 0; it < 400; ++it) {
    const cv::Size s = randomSize(rng, it, 100, 80, 4);
    const cv::Mat1b g = scene(s, it % 4, rng);
    double lo = rng.uniform(0.0, 120.0), hi = rng.uniform(0.0, 250.0);  // lo > hi too: both swap
    if (it % 7 == 0) lo = 30, hi = 75;
    if (it % 11 == 0) lo = 30.0 + rng.uniform(0, 3), hi = lo;
    cv::Mat1b want, got;
    cv::Canny(g, want, lo, hi, 3, false);
    cannyL1(g, lo, hi, got, scratch);
    ASSERT_EQ(firstDifference(want, got), "") << describe(it, s) << ", lo " << lo << ", hi " << hi;
    withEdges += cv::countNonZero(want) > 0;
  }
  EXPECT_GT(withEdges, 200);  // the comparison has edges to compare
  // A view with a stride: the image border is the view's (OpenCV on its copy).
  const cv::Mat1b big = scene({160, 90}, 1, rng);
  const cv::Mat1b view = big(cv::Rect(7, 5, 121, 77));
  cv::Mat1b want, got;
  cv::Canny(view.clone(), want, 20, 50, 3, false);
  cannyL1(view, 20, 50, got, scratch);
  EXPECT_EQ(firstDifference(want, got), "") << "view";
}

TEST(KernelEquivalence, cannyL1_equalsCvCanny_onAFullSizeFrame) {
  cv::RNG rng(17);
  CannyScratch scratch;
  for (int it = 0; it < 4; ++it) {
    const cv::Mat1b g = scene({320, 240}, 1 + it % 3, rng);
    cv::Mat1b want, got;
    cv::Canny(g, want, 30, 75, 3, false);  // OpenCV splits this one over its threads
    cannyL1(g, 30, 75, got, scratch);
    ASSERT_EQ(firstDifference(want, got), "") << describe(it, g.size());
    EXPECT_GT(cv::countNonZero(want), 0);
  }
}

TEST(KernelEquivalence, pyrDownEven_equalsCvPyrDown) {
  cv::RNG rng(9);
  PyrScratch scratch;
  for (int it = 0; it < 400; ++it) {
    cv::Size s = randomSize(rng, it, 120, 90, 6);
    if (it >= static_cast<int>(std::size(kTiny)) && it % 4 != 0)  // mostly even sizes: our path, not the fallback
      s = {std::max(4, s.width & ~1), std::max(4, s.height & ~1)};
    if (it == 20) s = {640, 480};
    cv::Mat1b g(s);
    rng.fill(g, cv::RNG::UNIFORM, 0, 256);
    if (it % 5 == 0) g.setTo(255);  // the largest sums
    cv::Mat want, got;
    cv::pyrDown(g, want);
    pyrDownEven(g, got, scratch);
    ASSERT_EQ(firstDifference(want, got), "") << describe(it, s);
  }
  const cv::Mat1b big = scene({200, 100}, 2, rng);
  const cv::Mat1b view = big(cv::Rect(3, 1, 150, 64));
  cv::Mat want, got;
  cv::pyrDown(view.clone(), want);
  pyrDownEven(view, got, scratch);
  EXPECT_EQ(firstDifference(want, got), "") << "view";
}

TEST(KernelEquivalence, blur3_equalsCvGaussianBlur3x3Replicate) {
  cv::RNG rng(11);
  std::vector<ushort> rowSums;
  for (int it = 0; it < 400; ++it) {
    cv::Size s = randomSize(rng, it, 120, 90, 5);
    if (it == 20) s = {320, 240};
    cv::Mat1b g(s);
    rng.fill(g, cv::RNG::UNIFORM, 0, 256);
    if (it % 5 == 0) g.setTo(255);  // the largest sums
    cv::Mat want, got;
    cv::GaussianBlur(g, want, cv::Size(3, 3), 0, 0, cv::BORDER_REPLICATE);
    blur3(g, got, rowSums);
    ASSERT_EQ(firstDifference(want, got), "") << describe(it, s);
  }
  const cv::Mat1b big = scene({130, 70}, 0, rng);
  const cv::Mat1b view = big(cv::Rect(5, 3, 97, 51));
  cv::Mat want, got;
  cv::GaussianBlur(view.clone(), want, cv::Size(3, 3), 0, 0, cv::BORDER_REPLICATE);
  blur3(view, got, rowSums);
  EXPECT_EQ(firstDifference(want, got), "") << "view";
}

namespace {

// ridgeFreeHalf as OpenCV calls (safe_region_check.hpp): the area-halved rows
// from top, closed then opened with a kRidgeHalf line down and across.
int ridgeFreeHalfByOpenCv(const cv::Mat1b& gray, const std::vector<int>& horizonRow, cv::Mat1b& half) {
  int top = gray.rows;
  for (int u = 0; u < gray.cols; ++u)
    top = std::min(top, horizonRow.empty() ? 0 : horizonRow[u] - detail::kAboveHorizon);
  top = std::clamp(top, 0, std::max(0, gray.rows - 2)) & ~1;
  cv::resize(gray.rowRange(top, gray.rows), half, {}, 0.5, 0.5, cv::INTER_AREA);
  const cv::Mat kv = cv::getStructuringElement(cv::MORPH_RECT, {1, detail::kRidgeHalf});
  const cv::Mat kh = cv::getStructuringElement(cv::MORPH_RECT, {detail::kRidgeHalf, 1});
  cv::Mat1b tmp;
  cv::morphologyEx(half, tmp, cv::MORPH_CLOSE, kv, {-1, -1}, 1, cv::BORDER_REPLICATE);
  cv::morphologyEx(tmp, half, cv::MORPH_CLOSE, kh, {-1, -1}, 1, cv::BORDER_REPLICATE);
  cv::morphologyEx(half, tmp, cv::MORPH_OPEN, kv, {-1, -1}, 1, cv::BORDER_REPLICATE);
  cv::morphologyEx(tmp, half, cv::MORPH_OPEN, kh, {-1, -1}, 1, cv::BORDER_REPLICATE);
  return top;
}

}  // namespace

TEST(KernelEquivalence, ridgeFreeHalf_equalsCvMorphologyCloseThenOpen) {
  cv::RNG rng(3);
  cv::Mat1b got, tmp;  // kept across cases
  for (int it = 0; it < 300; ++it) {
    cv::Size s = randomSize(rng, it, 90, 60, 8);
    s = {std::max(2, s.width), std::max(2, s.height)};  // a half image of at least one pixel
    cv::Mat1b g(s);
    if (it % 2) {
      rng.fill(g, cv::RNG::UNIFORM, 0, 256);
    } else {  // lines of every thickness on a near-flat floor: some removed, some kept
      rng.fill(g, cv::RNG::UNIFORM, 100, 110);
      for (int k = 0; k < 20; ++k)
        cv::line(g, {rng.uniform(0, s.width), rng.uniform(0, s.height)},
                 {rng.uniform(0, s.width), rng.uniform(0, s.height)}, rng.uniform(0, 256), rng.uniform(1, 8));
    }
    std::vector<int> horizon;
    if (it % 4 == 1) {
      horizon.resize(static_cast<size_t>(s.width));
      for (int& r : horizon) r = rng.uniform(-5, s.height + 20);
    }
    cv::Mat1b want;
    const int wantTop = ridgeFreeHalfByOpenCv(g, horizon, want);
    const int gotTop = detail::ridgeFreeHalf(g, horizon, got, tmp);
    ASSERT_EQ(wantTop, gotTop) << describe(it, s);
    ASSERT_EQ(firstDifference(want, got), "") << describe(it, s) << (horizon.empty() ? "" : ", with a horizon");
  }
}

namespace {

// maxPoolAtLeast2x2's definition (mask_kernels.hpp), pixel by pixel.
cv::Mat1b maxPoolByDefinition(const cv::Mat1f& e, float thr) {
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

}  // namespace

// The AVX2 loop (where the CPU has it: 32 columns a step), the 4-lane loop and
// the scalar tail against the definition, with NaN, both zeros and the threshold.
TEST(KernelEquivalence, maxPoolAtLeast2x2_equalsItsScalarDefinition_withNanAndSignedZeros) {
  cv::RNG rng(13);
  cv::Mat1b got;
  for (int it = 0; it < 400; ++it) {
    const cv::Size s = randomSize(rng, it, 200, 30, 4);
    cv::Mat1f m(s);
    for (float& x : m) {
      const int k = rng.uniform(0, 10);
      x = k == 0 ? NAN : k == 1 ? -0.0f : k == 2 ? 0.5f : k == 3 ? 0.0f : rng.uniform(0.0f, 1.0f);
    }
    const float thr = it % 3 ? 0.5f : it % 9 == 0 ? 0.0f : rng.uniform(0.0f, 1.0f);
    maxPoolAtLeast2x2(m, thr, got);
    ASSERT_EQ(firstDifference(maxPoolByDefinition(m, thr), got, "definition"), "") << describe(it, s) << ", thr " << thr;
  }
}
