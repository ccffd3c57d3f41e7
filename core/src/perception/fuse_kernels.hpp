#pragma once
// The weighted fusion's row kernel (segmenter.cpp, eq. 8.1), internal to the
// perception module; test_kernel_bits.cpp holds it to its definition.
#include <cstddef>

#include <opencv2/core.hpp>

namespace sightline {

// For the pixels u of whole groups of 16 from 0 (u < width rounded down to 16):
//   acc = src[0][u] * w[0], then acc = acc + src[k][u] * w[k] for k = 1 .. n-1
//   (each product rounded, no fused multiply-add), f = (acc < clampTo ? acc : clampTo),
//   dst[u] = f, mask[u] = (f >= thr ? 255 : 0)  (NaN is not >= thr).
// The SIMD minimum's order: a NaN sum becomes clampTo (+inf when not clamping).
// Returns the first pixel left (width rounded down to 16); n >= 1.
// `allowAvx2` false takes the 4-lane path even where the CPU has AVX2 (tests).
int fuseWeightedRow16(const float* const* src, const float* w, size_t n, float clampTo, float thr, int width,
                      float* dst, uchar* mask, bool allowAvx2 = true);

}  // namespace sightline
