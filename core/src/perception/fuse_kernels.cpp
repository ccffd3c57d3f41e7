// The weighted fusion's row kernel (fuse_kernels.hpp): AVX2 where the CPU has
// it, else OpenCV's 4-lane intrinsics, else plain code; the same bits each way.
#include "fuse_kernels.hpp"

#include <opencv2/core/hal/intrin.hpp>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define SIGHTLINE_FUSE_AVX2 1
#endif

namespace sightline {
namespace {

#ifdef SIGHTLINE_FUSE_AVX2
bool cpuHasAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
}

// Eight pixels from u: the sum in the definition's order (mul then add: the
// target has no FMA, so the compiler cannot contract them), min_ps(acc, c)
// being (acc < c ? acc : c) as the definition's minimum.
template <size_t N>
__attribute__((target("avx2"))) inline __m256 fused8(const float* const* src, const __m256* w, size_t n, int u) {
  __m256 acc = _mm256_mul_ps(_mm256_loadu_ps(src[0] + u), w[0]);
  if constexpr (N == 0) {  // any n: a loop over the inputs
    for (size_t k = 1; k < n; ++k) acc = _mm256_add_ps(_mm256_mul_ps(_mm256_loadu_ps(src[k] + u), w[k]), acc);
  } else {
    for (size_t k = 1; k < N; ++k) acc = _mm256_add_ps(_mm256_mul_ps(_mm256_loadu_ps(src[k] + u), w[k]), acc);
  }
  return acc;
}

// N inputs (1 .. 4; 0 for any n, with n <= 8 weights in registers held by the caller).
template <size_t N>
__attribute__((target("avx2"))) int rowAvx2(const float* const* src, const __m256* w, size_t n, __m256 c, __m256 t,
                                            int width, float* dst, uchar* mask) {
  int u = 0;
  for (; u + 16 <= width; u += 16) {
    const __m256 f0 = _mm256_min_ps(fused8<N>(src, w, n, u), c);
    const __m256 f1 = _mm256_min_ps(fused8<N>(src, w, n, u + 8), c);
    _mm256_storeu_ps(dst + u, f0);
    _mm256_storeu_ps(dst + u + 8, f1);
    const __m256i m0 = _mm256_castps_si256(_mm256_cmp_ps(f0, t, _CMP_GE_OQ));
    const __m256i m1 = _mm256_castps_si256(_mm256_cmp_ps(f1, t, _CMP_GE_OQ));
    // 32-bit masks to bytes: the lane-wise pack interleaves the 128-bit halves, the permute restores the order.
    const __m256i w16 = _mm256_permute4x64_epi64(_mm256_packs_epi32(m0, m1), 0xD8);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(mask + u),
                     _mm_packs_epi16(_mm256_castsi256_si128(w16), _mm256_extracti128_si256(w16, 1)));
  }
  return u;
}

__attribute__((target("avx2"))) int fuseAvx2(const float* const* src, const float* w, size_t n, float clampTo,
                                             float thr, int width, float* dst, uchar* mask) {
  __m256 wv[8];
  for (size_t k = 0; k < n; ++k) wv[k] = _mm256_set1_ps(w[k]);
  const __m256 c = _mm256_set1_ps(clampTo), t = _mm256_set1_ps(thr);
  switch (n) {
    case 1: return rowAvx2<1>(src, wv, n, c, t, width, dst, mask);
    case 2: return rowAvx2<2>(src, wv, n, c, t, width, dst, mask);
    case 3: return rowAvx2<3>(src, wv, n, c, t, width, dst, mask);
    case 4: return rowAvx2<4>(src, wv, n, c, t, width, dst, mask);
    default: return rowAvx2<0>(src, wv, n, c, t, width, dst, mask);
  }
}
#endif

}  // namespace

int fuseWeightedRow16(const float* const* src, const float* w, size_t n, float clampTo, float thr, int width,
                      float* dst, uchar* mask, bool allowAvx2) {
#ifdef SIGHTLINE_FUSE_AVX2
  if (allowAvx2 && n <= 8 && cpuHasAvx2()) return fuseAvx2(src, w, n, clampTo, thr, width, dst, mask);
#else
  (void)allowAvx2;
#endif
  int u = 0;
#if CV_SIMD128
  const cv::v_float32x4 c = cv::v_setall_f32(clampTo), t = cv::v_setall_f32(thr);
  // v_muladd without FMA in the baseline is a product then a sum; v_min is min_ps.
  const auto fused4 = [&](int x) {
    cv::v_float32x4 acc = cv::v_load(src[0] + x) * cv::v_setall_f32(w[0]);
    for (size_t k = 1; k < n; ++k) acc = cv::v_muladd(cv::v_load(src[k] + x), cv::v_setall_f32(w[k]), acc);
    return cv::v_min(acc, c);
  };
  for (; u + 16 <= width; u += 16) {
    const cv::v_float32x4 f0 = fused4(u), f1 = fused4(u + 4), f2 = fused4(u + 8), f3 = fused4(u + 12);
    cv::v_store(dst + u, f0);
    cv::v_store(dst + u + 4, f1);
    cv::v_store(dst + u + 8, f2);
    cv::v_store(dst + u + 12, f3);
    cv::v_store(mask + u, cv::v_pack_b(cv::v_reinterpret_as_u32(f0 >= t), cv::v_reinterpret_as_u32(f1 >= t),
                                       cv::v_reinterpret_as_u32(f2 >= t), cv::v_reinterpret_as_u32(f3 >= t)));
  }
#else
  for (const int end = width / 16 * 16; u < end; ++u) {
    float acc = src[0][u] * w[0];
    for (size_t k = 1; k < n; ++k) acc = src[k][u] * w[k] + acc;
    const float f = acc < clampTo ? acc : clampTo;
    dst[u] = f;
    mask[u] = f >= thr ? 255 : 0;
  }
#endif
  return u;
}

}  // namespace sightline
