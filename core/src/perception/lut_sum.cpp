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
// Eight pixels at q: two 16-byte loads hold their 24 bytes (the second reads
// up to byte 27); byte shuffles spread each channel into 32-bit indices; one
// gather per table. The sum's order and std::max(0, s) = max_ps(s, 0),
// std::min(1, m) = min_ps(m, 1) keep the plain loop's results exactly.
__attribute__((target("avx2"))) inline __m256 clampedSum8(const uchar* q, const float (&t)[3][256]) {
  const __m128i sb = _mm_setr_epi8(0, -1, -1, -1, 3, -1, -1, -1, 6, -1, -1, -1, 9, -1, -1, -1);
  const __m128i sg = _mm_setr_epi8(1, -1, -1, -1, 4, -1, -1, -1, 7, -1, -1, -1, 10, -1, -1, -1);
  const __m128i sr = _mm_setr_epi8(2, -1, -1, -1, 5, -1, -1, -1, 8, -1, -1, -1, 11, -1, -1, -1);
  const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q));
  const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 12));
  const __m256i ib = _mm256_set_m128i(_mm_shuffle_epi8(b, sb), _mm_shuffle_epi8(a, sb));
  const __m256i ig = _mm256_set_m128i(_mm_shuffle_epi8(b, sg), _mm_shuffle_epi8(a, sg));
  const __m256i ir = _mm256_set_m128i(_mm_shuffle_epi8(b, sr), _mm_shuffle_epi8(a, sr));
  const __m256 s = _mm256_add_ps(_mm256_add_ps(_mm256_i32gather_ps(t[0], ib, 4), _mm256_i32gather_ps(t[1], ig, 4)),
                                 _mm256_i32gather_ps(t[2], ir, 4));
  return _mm256_min_ps(_mm256_max_ps(s, _mm256_setzero_ps()), _mm256_set1_ps(1.0f));
}

// Returns the first pixel left to do.
__attribute__((target("avx2"))) int rowAvx2(const uchar* q, int n, const float (&t)[3][256], float* e) {
  int u = 0;
  for (; u + 10 <= n; u += 8) _mm256_storeu_ps(e + u, clampedSum8(q + 3 * u, t));
  return u;
}

// Only the eight-pixel blocks holding a gate >= 0.5; the others keep e.
__attribute__((target("avx2"))) int rowGatedAvx2(const uchar* q, int n, const float (&t)[3][256], const float* gate,
                                                 float* e) {
  const __m256 half = _mm256_set1_ps(0.5f);
  int u = 0;
  for (; u + 10 <= n; u += 8)
    if (_mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(gate + u), half, _CMP_GE_OQ)))
      _mm256_storeu_ps(e + u, clampedSum8(q + 3 * u, t));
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

namespace {
// One row of clampedLutSum3: e[u] for the n pixels of q (three bytes each).
void clampedLutSum3Row(const uchar* q, int n, const float (&t)[3][256], float* e) {
  int from = 0;
#ifdef SIGHTLINE_LUT_AVX2
  if (lutSumUsesAvx2()) from = rowAvx2(q, n, t, e);
#endif
  rowPlain(q, from, n, t, e);
}
}  // namespace

void clampedLutSum3RowWhere(const uchar* q, int n, const float (&t)[3][256], const float* gate, float* e) {
  int from = 0;
#ifdef SIGHTLINE_LUT_AVX2
  if (lutSumUsesAvx2()) from = rowGatedAvx2(q, n, t, gate, e);
#endif
  for (int u = from; u < n; ++u)
    if (gate[u] >= 0.5f) rowPlain(q, u, u + 1, t, e);
}

void clampedLutSum3(const cv::Mat& src, const float (&t)[3][256], cv::Mat1f& map) {
  CV_Assert(src.type() == CV_8UC3);
  map.create(src.size());
  for (int v = 0; v < src.rows; ++v) clampedLutSum3Row(src.ptr<uchar>(v), src.cols, t, map.ptr<float>(v));
}

}  // namespace sightline
