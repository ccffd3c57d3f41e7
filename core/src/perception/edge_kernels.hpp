#pragma once
// The edge method's image kernels (edge_temporal_detectors.cpp): each gives
// the pixels of the OpenCV call it replaces to the bit, with its buffers kept
// between frames. Internal to the perception module; the tests hold them to
// OpenCV (test_kernel_equivalence.cpp).
#include <vector>

#include <opencv2/core.hpp>

namespace sightline {

// Canny with a 3 x 3 Sobel and the L1 gradient, the edge pixels of
// cv::Canny(src, edges, lo, hi, 3, false) to the bit, on one core and with
// buffers kept between frames (cv::Canny allocates its map, gradient images
// and a deque every call; here that cost as much as the work).
//   gradient: Sobel with replicated borders; m = |dx| + |dy|, 0 outside the image;
//   candidates: m > floor(lo) and not smaller than its two neighbours across the
//     gradient (horizontal, vertical or diagonal by tan 22.5 / 67.5, ties
//     broken as OpenCV does); strong when also m > floor(hi);
//   edges: the candidates 8-connected to a strong one.
struct CannyScratch {
  std::vector<short> v, d;       // one row's vertical [1 2 1] sum and difference, one column of border each side
  std::vector<short> rows[3];    // ring of dx, dy, m rows (m with a zero column each side)
  std::vector<short> zeros;      // the m row above the first and below the last
  std::vector<uchar> map;        // 1 no edge, 0 candidate, 2 edge; a border of 1s
  std::vector<uchar*> stack;    // W x H entries: a pixel is pushed at most once
};

// cv::pyrDown of an 8-bit image of even width and height to the bit
// ([1 4 6 4 1] / 16 both ways, BORDER_REFLECT_101, (sum + 128) >> 8), with
// the row sums in 16-bit lanes (at most 16 * 16 * 255 + 128 < 2^16) and its
// buffers kept; other sizes go to cv::pyrDown.
struct PyrScratch {
  std::vector<uchar> padded;            // a source row, 2 reflected pixels each side (and slack for the vector loads)
  std::vector<ushort> sums[5];          // ring of horizontal sums, per source row
};
void pyrDownEven(const cv::Mat& src, cv::Mat& dst, PyrScratch& ps);

// cv::GaussianBlur(src, dst, {3, 3}, 0, 0, BORDER_REPLICATE) of an 8-bit
// image to the bit: OpenCV's fixed-point [1 2 1] / 4 both ways rounds once,
// (S + 8) >> 4 of the integer sum S; here in 16-bit lanes (S <= 16 * 255),
// with its row buffer kept.
// src 8-bit, one channel, not empty; dst is created of its size.
void blur3(const cv::Mat& src, cv::Mat& dst, std::vector<ushort>& vbuf);

// The edges (0 / 255, src's size) of cv::Canny(src, edges, lo, hi, 3, false);
// lo and hi are swapped when lo > hi.
void cannyL1(const cv::Mat1b& src, double lo, double hi, cv::Mat1b& edges, CannyScratch& s);

// Whether the kernels may take their AVX2 loops (default true; they do only
// where the CPU has AVX2): false holds them to their 4-lane loops, for tests.
// Not synchronised: set it while no kernel runs.
void allowEdgeKernelsAvx2(bool on);

}  // namespace sightline
