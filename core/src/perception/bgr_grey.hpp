#pragma once
// BGR to grey for the segmenter (internal to the perception module); the
// pixels of cv::cvtColor(src, dst, COLOR_BGR2GRAY) to the bit
// (test_kernel_bits.cpp checks every colour).
#include <opencv2/core.hpp>

namespace sightline {

// dst (8-bit, src's size) = (3735 B + 19235 G + 9798 R + 2^14) >> 15 per pixel
// of the 8-bit 3-channel src: OpenCV's fixed-point Li et al. eq. 1 weights
// (0.114, 0.587, 0.299 in 15 bits). AVX2 where the CPU has it, 32 pixels a
// step; cv::cvtColor otherwise (or when `allowAvx2` is false).
void bgrToGrey(const cv::Mat& src, cv::Mat1b& dst, bool allowAvx2 = true);

}  // namespace sightline
