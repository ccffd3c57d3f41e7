// The mask kernels of the run filters and the fusion hold to their plain
// definitions, written out here: nonzeroBits (row_bits.hpp) bit by bit, for
// every length and alignment its 64- and 16-byte loops and tail meet; the
// narrow-run filter's stroke-width test (segmenter.hpp) against a per-pixel
// table of column runs and a full scan of each run; the weighted fusion's row
// kernel (fuse_kernels.hpp) on both of its vector paths, NaN, infinities and
// signed zeros included; BGR to grey (bgr_grey.hpp) against cv::cvtColor for
// every colour and on views with a stride; the flat-run filter's 16-bit table
// (flat_runs.hpp) against its float table; the edge kernels' 4-lane loops
// (edge_kernels.hpp, AVX2 turned off) against OpenCV.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../../../core/src/perception/bgr_grey.hpp"
#include "../../../core/src/perception/edge_kernels.hpp"
#include "../../../core/src/perception/flat_runs.hpp"
#include "../../../core/src/perception/fuse_kernels.hpp"
#include "../../../core/src/perception/row_bits.hpp"
#include "sightline/perception/mask_kernels.hpp"
#include "sightline/perception/segmenter.hpp"

using namespace sightline;

TEST(KernelBits, nonzeroBits_equalsItsByteDefinition_forEveryLengthAndOffset) {
  cv::RNG rng(21);
  std::vector<uchar> bytes(300);
  for (int n = 0; n <= 260; ++n)
    for (int offset = 0; offset < 3; ++offset) {
      for (uchar& b : bytes) b = rng.uniform(0, 4) == 0 ? static_cast<uchar>(rng.uniform(1, 256)) : 0;
      const uchar* p = bytes.data() + offset;
      std::vector<std::uint64_t> bits(static_cast<size_t>(detail::bitWords(n)) + 1, 0xA5A5A5A5A5A5A5A5ull);
      detail::nonzeroBits(p, n, bits.data());
      for (int k = 0; k < detail::bitWords(n) * 64; ++k) {
        const bool want = k < n && p[k] != 0;
        const bool got = (bits[static_cast<size_t>(k >> 6)] >> (k & 63)) & 1;
        ASSERT_EQ(want, got) << "n " << n << ", offset " << offset << ", bit " << k;
      }
      // Only its own words are written.
      ASSERT_EQ(bits.back(), 0xA5A5A5A5A5A5A5A5ull) << "n " << n;
    }
}

namespace {

// removeNarrowRuns with the depth table as the header defines it: per pixel
// the length of its column run (runs touching the top or bottom border are
// tall), read before anything is cleared; per row, each run not touching the
// left or right border is cleared when narrower than need, or when
// (need / row run)^2 + (needDepth / tallest column run through it)^2 > 1.
int narrowRunsByDefinition(cv::Mat1b& m, const std::vector<float>& need, const std::vector<float>& depth) {
  const int H = m.rows, W = m.cols;
  cv::Mat1w run(H, W, std::uint16_t(0));
  for (int u = 0; u < W; ++u)
    for (int v = 0; v < H;) {
      if (!m(v, u)) {
        ++v;
        continue;
      }
      int e = v;
      while (e < H && m(e, u)) ++e;
      const int len = v == 0 || e == H ? 0xFFFF : std::min(e - v, 0xFFFE);
      for (int k = v; k < e; ++k) run(k, u) = static_cast<std::uint16_t>(len);
      v = e;
    }
  int cleared = 0;
  for (int v = 0; v < H; ++v) {
    if (need[v] <= 1.0f) continue;
    for (int u = 0; u < W;) {
      if (!m(v, u)) {
        ++u;
        continue;
      }
      int e = u;
      while (e < W && m(v, e)) ++e;
      const int start = u;
      u = e;
      if (start == 0 || e == W) continue;
      const float across = static_cast<float>(e - start);
      bool narrow = across < need[v];
      if (!narrow && depth[v] > 0.0f) {
        std::uint16_t tall = 0;
        for (int k = start; k < e; ++k) tall = std::max(tall, run(v, k));
        const float a = need[v] / across, b = depth[v] / static_cast<float>(tall);
        narrow = a * a + b * b > 1.0f;
      }
      if (narrow) {
        for (int k = start; k < e; ++k) m(v, k) = 0;
        cleared += e - start;
      }
    }
  }
  return cleared;
}

}  // namespace

// Random masks of blocks, lines and specks at several sizes (the column bits'
// partial last word included), with and without the transposed copy.
TEST(KernelBits, narrowRunsWithDepth_equalItsDefinition) {
  cv::RNG rng(23);
  const cv::Size sizes[] = {{7, 5}, {40, 63}, {33, 64}, {70, 65}, {129, 100}, {200, 130}, {64, 200}};
  for (int it = 0; it < 140; ++it) {
    const cv::Size s = sizes[it % std::size(sizes)];
    cv::Mat1b mask(s, uchar(0));
    for (int k = 0; k < 12; ++k)
      cv::rectangle(mask, {rng.uniform(0, s.width), rng.uniform(0, s.height)},
                    {rng.uniform(0, s.width), rng.uniform(0, s.height)}, 255, k % 3 == 0 ? -1 : rng.uniform(1, 4));
    for (int k = 0; k < s.area() / 20; ++k) mask(rng.uniform(0, s.height), rng.uniform(0, s.width)) = 255;
    std::vector<float> need(s.height), depth(s.height);
    for (int v = 0; v < s.height; ++v) {
      need[v] = rng.uniform(0, 5) == 0 ? 0.0f : rng.uniform(0.5f, 14.0f);
      depth[v] = rng.uniform(0, 5) == 0 ? 0.0f : rng.uniform(0.5f, 30.0f);
    }
    cv::Mat1b want = mask.clone(), got = mask.clone(), gotT;
    const int wantCleared = narrowRunsByDefinition(want, need, depth);
    const bool withT = it % 2 == 0;
    if (withT) transposeMask(got, gotT);
    const int cleared = removeNarrowRuns(got, need, withT ? &gotT : nullptr, &depth);
    ASSERT_EQ(cleared, wantCleared) << "case " << it;
    ASSERT_EQ(cv::countNonZero(want != got), 0) << "case " << it;
    if (withT) {
      cv::Mat1b back;
      cv::transpose(gotT, back);
      ASSERT_EQ(cv::countNonZero(back != got), 0) << "case " << it;
    }
  }
}

// The definition: products rounded one by one and summed in order, the
// minimum as (acc < c ? acc : c), the threshold as f >= thr, over whole groups of 16.
TEST(KernelBits, fuseWeightedRow16_equalsItsDefinition_onBothVectorPaths) {
  cv::RNG rng(29);
  const float inf = std::numeric_limits<float>::infinity();
  for (int it = 0; it < 300; ++it) {
    const size_t n = 1 + static_cast<size_t>(it % 10);
    const int width = it < 40 ? it : rng.uniform(0, 150);
    std::vector<std::vector<float>> maps(n, std::vector<float>(static_cast<size_t>(width) + 1));
    std::vector<const float*> src(n);
    std::vector<float> w(n);
    for (size_t k = 0; k < n; ++k) {
      for (float& x : maps[k]) {
        const int c = rng.uniform(0, 24);
        x = c == 0 ? NAN : c == 1 ? -0.0f : c == 2 ? inf : c == 3 ? 0.5f : rng.uniform(0.0f, 1.0f);
      }
      src[k] = maps[k].data();
      w[k] = it % 7 == 0 ? -0.0f : rng.uniform(0.0f, 1.5f);
    }
    const float clampTo = it % 2 ? 1.0f : inf, thr = it % 5 == 0 ? 0.0f : rng.uniform(0.0f, 1.0f);
    const int end = width / 16 * 16;
    std::vector<float> want(static_cast<size_t>(width), 7.0f);
    std::vector<uchar> wantMask(static_cast<size_t>(width), 7);
    for (int u = 0; u < end; ++u) {
      float acc = src[0][u] * w[0];
      for (size_t k = 1; k < n; ++k) {
        const float p = src[k][u] * w[k];
        acc = p + acc;
      }
      const float f = acc < clampTo ? acc : clampTo;
      want[static_cast<size_t>(u)] = f;
      wantMask[static_cast<size_t>(u)] = f >= thr ? 255 : 0;
    }
    for (const bool avx2 : {true, false}) {
      std::vector<float> got(static_cast<size_t>(width), 7.0f);
      std::vector<uchar> gotMask(static_cast<size_t>(width), 7);
      const int done = fuseWeightedRow16(src.data(), w.data(), n, clampTo, thr, width, got.data(), gotMask.data(), avx2);
      ASSERT_EQ(done, end) << "case " << it;
      // Bit for bit; a width of 0 leaves want empty, and memcmp of its null data is undefined (UBSan).
      ASSERT_EQ(want.empty() ? 0 : std::memcmp(want.data(), got.data(), want.size() * sizeof(float)), 0)
          << "case " << it << ", avx2 " << avx2;
      ASSERT_EQ(wantMask, gotMask) << "case " << it << ", avx2 " << avx2;
    }
  }
}

// All 2^24 colours (one continuous 4096 x 4096 image), then random images of
// tiny, odd and frame sizes, some as views of a larger image (rows with a stride).
TEST(KernelBits, bgrToGrey_equalsCvCvtColor_forEveryColourAndOnViews) {
  cv::Mat all(4096, 4096, CV_8UC3);
  for (int v = 0; v < all.rows; ++v)
    for (int u = 0; u < all.cols; ++u) {
      const int c = v * 4096 + u;
      all.at<cv::Vec3b>(v, u) = {static_cast<uchar>(c & 255), static_cast<uchar>(c >> 8 & 255), static_cast<uchar>(c >> 16)};
    }
  cv::Mat want;
  cv::Mat1b got;
  cv::cvtColor(all, want, cv::COLOR_BGR2GRAY);
  bgrToGrey(all, got);
  ASSERT_EQ(cv::countNonZero(want != got), 0);
  cv::RNG rng(31);
  for (int it = 0; it < 200; ++it) {
    const cv::Size s = it < 40 ? cv::Size(1 + it, 1 + it % 3) : it % 10 == 0 ? cv::Size(640, 480)
                                                                           : cv::Size(rng.uniform(1, 300), rng.uniform(1, 40));
    cv::Mat big(s.height + 2, s.width + 5, CV_8UC3);
    rng.fill(big, cv::RNG::UNIFORM, 0, 256);
    const cv::Mat img = it % 2 ? big(cv::Rect(3, 1, s.width, s.height)) : big(cv::Rect(0, 0, s.width, s.height)).clone();
    cv::cvtColor(img, want, cv::COLOR_BGR2GRAY);
    for (const bool avx2 : {true, false}) {
      cv::Mat1b out;
      bgrToGrey(img, out, avx2);
      ASSERT_EQ(out.size(), img.size()) << "case " << it;
      ASSERT_EQ(cv::countNonZero(want != out), 0) << "case " << it << ", avx2 " << avx2;
    }
  }
}

// Tables with NaN, both infinities, values far outside the rows, and values at
// and next to the rounding boundary (need + 0.5 a whole row); random masks.
TEST(KernelBits, flatRunsWithTheCompactTable_clearWhatTheFloatTableClears) {
  cv::RNG rng(37);
  const float inf = std::numeric_limits<float>::infinity();
  for (int it = 0; it < 120; ++it) {
    const int W = 1 + rng.uniform(0, 90), H = 1 + rng.uniform(0, 150);
    cv::Mat1b t(W, H);  // transposed: row u is image column u
    rng.fill(t, cv::RNG::UNIFORM, 0, 2);
    t *= 255;
    for (int k = 0; k < 6; ++k) t.row(rng.uniform(0, W)).colRange(0, rng.uniform(0, H + 1)).setTo(255);
    std::vector<int> horizon(static_cast<size_t>(W));
    for (int& h : horizon) h = rng.uniform(0, 5) == 0 ? H + rng.uniform(0, 3) : rng.uniform(0, H);
    std::vector<float> raised(static_cast<size_t>(W) * H);
    for (float& x : raised) {
      const int c = rng.uniform(0, 12);
      const float row = static_cast<float>(rng.uniform(-3, H + 3));
      x = c == 0 ? NAN : c == 1 ? -inf : c == 2 ? inf : c == 3 ? 1e9f : c == 4 ? -1e9f
          : c == 5 ? row - 0.5f : c == 6 ? std::nextafter(row - 0.5f, -inf) : c == 7 ? std::nextafter(row - 0.5f, inf)
                   : rng.uniform(-5.0f, static_cast<float>(H) + 5.0f);
    }
    cv::Mat1b wantT = t.clone(), gotT = t.clone(), want, got;
    cv::transpose(t, want);
    got = want.clone();
    const int n = removeFlatRunsMirrored(wantT, horizon, raised, &want);
    ASSERT_EQ(removeFlatRunsMirrored(gotT, horizon, flatRunKeepTable(raised), &got), n) << "case " << it;
    ASSERT_EQ(cv::countNonZero(wantT != gotT), 0) << "case " << it;
    ASSERT_EQ(cv::countNonZero(want != got), 0) << "case " << it;
  }
}

// test_kernel_equivalence.cpp holds the kernels to OpenCV with whatever vector
// loops the CPU runs; here the same on the 4-lane loops alone (which an AVX2
// CPU otherwise runs only at the ends of rows).
TEST(KernelBits, edgeKernelsWithoutAvx2_equalOpenCv) {
  allowEdgeKernelsAvx2(false);
  cv::RNG rng(41);
  CannyScratch canny;
  PyrScratch pyr;
  std::vector<ushort> rowSums;
  for (int it = 0; it < 60; ++it) {
    const cv::Size s = it % 6 == 0 ? cv::Size(320, 240) : cv::Size(2 * rng.uniform(2, 90), 2 * rng.uniform(2, 40));
    cv::Mat1b g(s);
    rng.fill(g, cv::RNG::UNIFORM, 0, 256);
    if (it % 2) cv::GaussianBlur(g, g, {5, 5}, 0);
    cv::Mat want, got;
    cv::Mat1b edges;
    cv::Canny(g, want, 20.0 + it, 50.0 + 2 * it, 3, false);
    cannyL1(g, 20.0 + it, 50.0 + 2 * it, edges, canny);
    EXPECT_EQ(cv::countNonZero(want != edges), 0) << "Canny, case " << it;
    cv::pyrDown(g, want);
    pyrDownEven(g, got, pyr);
    EXPECT_EQ(cv::countNonZero(want != got), 0) << "pyrDown, case " << it;
    cv::GaussianBlur(g, want, {3, 3}, 0, 0, cv::BORDER_REPLICATE);
    blur3(g, got, rowSums);
    EXPECT_EQ(cv::countNonZero(want != got), 0) << "blur, case " << it;
  }
  allowEdgeKernelsAvx2(true);
}
