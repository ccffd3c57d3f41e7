// BGR to grey (bgr_grey.hpp).
#include "bgr_grey.hpp"

#include <opencv2/imgproc.hpp>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define SIGHTLINE_GREY_AVX2 1
#endif

namespace sightline {
namespace {

constexpr int kBY = 3735, kGY = 19235, kRY = 9798, kShift = 15;

inline uchar greyOf(const uchar* q) {
  return static_cast<uchar>((q[0] * kBY + q[1] * kGY + q[2] * kRY + (1 << (kShift - 1))) >> kShift);
}

#ifdef SIGHTLINE_GREY_AVX2
bool cpuHasAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
}

// Eight pixels from q (four per 128-bit lane, read from q and q + 12: 28
// bytes), as 32-bit greys: (b, g) and (r, 1) pairs of 16-bit lanes multiplied
// and summed by madd, with the rounding 2^14 as 1 x 2^14.
__attribute__((target("avx2"))) inline __m256i grey8(const uchar* q) {
  const __m256i bg = _mm256_setr_epi8(0, -1, 1, -1, 3, -1, 4, -1, 6, -1, 7, -1, 9, -1, 10, -1,  //
                                      0, -1, 1, -1, 3, -1, 4, -1, 6, -1, 7, -1, 9, -1, 10, -1);
  const __m256i r = _mm256_setr_epi8(2, -1, -1, -1, 5, -1, -1, -1, 8, -1, -1, -1, 11, -1, -1, -1,  //
                                     2, -1, -1, -1, 5, -1, -1, -1, 8, -1, -1, -1, 11, -1, -1, -1);
  const __m256i one = _mm256_set1_epi32(1 << 16);  // the 1 in each (r, 1) pair
  const __m256i cbg = _mm256_set1_epi32(kBY | kGY << 16), cr = _mm256_set1_epi32(kRY | (1 << (kShift - 1)) << 16);
  const __m256i px = _mm256_inserti128_si256(
      _mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(q))),
      _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 12)), 1);
  const __m256i s = _mm256_add_epi32(_mm256_madd_epi16(_mm256_shuffle_epi8(px, bg), cbg),
                                     _mm256_madd_epi16(_mm256_or_si256(_mm256_shuffle_epi8(px, r), one), cr));
  return _mm256_srli_epi32(s, kShift);
}

// n pixels of a row (or of a continuous image); returns the first left to do
// (the last group's loads read 4 bytes past its pixels, so it stops 2 pixels short).
__attribute__((target("avx2"))) long greyRowAvx2(const uchar* q, uchar* d, long n) {
  // The packs interleave the 128-bit lanes: groups of four pixels end up in
  // the order 0 2 4 6 | 1 3 5 7, which the permute undoes.
  const __m256i order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
  long u = 0;
  for (; u + 34 <= n; u += 32) {
    const __m256i a = _mm256_packus_epi32(grey8(q + 3 * u), grey8(q + 3 * u + 24));
    const __m256i b = _mm256_packus_epi32(grey8(q + 3 * u + 48), grey8(q + 3 * u + 72));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(d + u),
                        _mm256_permutevar8x32_epi32(_mm256_packus_epi16(a, b), order));
  }
  for (; u + 10 <= n; u += 8) {
    const __m256i g = grey8(q + 3 * u);
    const __m128i w = _mm_packus_epi32(_mm256_castsi256_si128(g), _mm256_extracti128_si256(g, 1));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(d + u), _mm_packus_epi16(w, w));
  }
  return u;
}
#endif

}  // namespace

void bgrToGrey(const cv::Mat& src, cv::Mat1b& dst, bool allowAvx2) {
  CV_Assert(src.type() == CV_8UC3);
#ifdef SIGHTLINE_GREY_AVX2
  if (allowAvx2 && cpuHasAvx2() && src.data != dst.data) {
    dst.create(src.size());
    // A continuous image is one long row: only its very end is left to the plain loop.
    const bool flat = src.isContinuous() && dst.isContinuous();
    const int rows = flat ? 1 : src.rows;
    const long n = flat ? static_cast<long>(src.total()) : src.cols;
    for (int v = 0; v < rows; ++v) {
      const uchar* q = src.ptr<uchar>(v);
      uchar* d = dst.ptr<uchar>(v);
      for (long u = greyRowAvx2(q, d, n); u < n; ++u) d[u] = greyOf(q + 3 * u);
    }
    return;
  }
#endif
  cv::cvtColor(src, dst, cv::COLOR_BGR2GRAY);
}

}  // namespace sightline
