#pragma once
// Per-pixel sum of three table lookups, clamped to [0,1]: the colour
// detector's eq. 5.1 evidence with the ramp folded into the tables.
#include <opencv2/core.hpp>

namespace sightline {

// map(v, u) = std::min(1.0f, std::max(0.0f, t[0][p0] + t[1][p1] + t[2][p2]))
// for the pixel (p0, p1, p2) of the 8-bit three-channel `src`, summed left to
// right. With AVX2 (checked at run time) eight pixels at a time through
// gathers, bit for bit the same; otherwise the plain loop.
void clampedLutSum3(const cv::Mat& src, const float (&t)[3][256], cv::Mat1f& map);

// The row where gate[u] >= 0.5 (at least; other pixels may be written too).
void clampedLutSum3RowWhere(const uchar* q, int n, const float (&t)[3][256], const float* gate, float* e);

// Whether clampedLutSum3 takes the AVX2 path on this machine.
bool lutSumUsesAvx2();

}  // namespace sightline
