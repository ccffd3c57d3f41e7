// Three table lookups per pixel (lut_sum.hpp).
#include "sightline/perception/lut_sum.hpp"

#include <algorithm>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define SIGHTLINE_LUT_AVX2 1
#endif

namespace sightline {
namespace {

void rowPlain(const uchar* q, int from, int n, const float (&t)[3][256], float* e) {
  q += 3 * from;
  for (int u = from; u < n; ++u, q += 3) e[u] = std::min(1.0f, std::max(0.0f, t[0][q[0]] + t[1][q[1]] + t[2][q[2]]));
}

#ifdef SIGHTLINE_LUT_AVX2
// Eight pixels a step: two 16-byte loads hold their 24 bytes; byte shuffles
// spread each channel into 32-bit indices; one gather per table. The sum's
// order and std::max(0, s) = max_ps(s, 0), std::min(1, m) = min_ps(m, 1) keep
// the plain loop's results exactly. Returns the first pixel left to do.
__attribute__((target("avx2"))) int rowAvx2(const uchar* q, int n, const float (&t)[3][256], float* e) {
  const __m128i sb = _mm_setr_epi8(0, -1, -1, -1, 3, -1, -1, -1, 6, -1, -1, -1, 9, -1, -1, -1);
  const __m128i sg = _mm_setr_epi8(1, -1, -1, -1, 4, -1, -1, -1, 7, -1, -1, -1, 10, -1, -1, -1);
  const __m128i sr = _mm_setr_epi8(2, -1, -1, -1, 5, -1, -1, -1, 8, -1, -1, -1, 11, -1, -1, -1);
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  int u = 0;
  for (; u + 10 <= n; u += 8) {  // the second load reads up to byte 3u + 27
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 3 * u));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 3 * u + 12));
    const __m256i ib = _mm256_set_m128i(_mm_shuffle_epi8(b, sb), _mm_shuffle_epi8(a, sb));
    const __m256i ig = _mm256_set_m128i(_mm_shuffle_epi8(b, sg), _mm_shuffle_epi8(a, sg));
    const __m256i ir = _mm256_set_m128i(_mm_shuffle_epi8(b, sr), _mm_shuffle_epi8(a, sr));
    const __m256 s = _mm256_add_ps(_mm256_add_ps(_mm256_i32gather_ps(t[0], ib, 4), _mm256_i32gather_ps(t[1], ig, 4)),
                                   _mm256_i32gather_ps(t[2], ir, 4));
    _mm256_storeu_ps(e + u, _mm256_min_ps(_mm256_max_ps(s, zero), one));
  }
  return u;
}
#endif

}  // namespace

bool lutSumUsesAvx2() {
#ifdef SIGHTLINE_LUT_AVX2
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
#else
  return false;
#endif
}

void clampedLutSum3(const cv::Mat& src, const float (&t)[3][256], cv::Mat1f& map) {
  CV_Assert(src.type() == CV_8UC3);
  map.create(src.size());
  const bool avx2 = lutSumUsesAvx2();
  for (int v = 0; v < src.rows; ++v) {
    const uchar* q = src.ptr<uchar>(v);
    float* e = map.ptr<float>(v);
    int from = 0;
#ifdef SIGHTLINE_LUT_AVX2
    if (avx2) from = rowAvx2(q, src.cols, t, e);
#endif
    rowPlain(q, from, src.cols, t, e);
  }
}

}  // namespace sightline
