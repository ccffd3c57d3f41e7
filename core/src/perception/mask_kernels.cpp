// The connected-floor check's full-resolution passes (mask_kernels.hpp).
#include "sightline/perception/mask_kernels.hpp"

#include <algorithm>
#include <cstdlib>
#include <vector>

#include <opencv2/core/hal/intrin.hpp>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#endif

namespace sightline {
namespace {

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SIGHTLINE_KERNELS_AVX2 1
// 32 pixels a step: |p - q| > t as 0xFF bytes (both saturating differences
// below t), widened to 1.0f / 0.0f eight at a time. Adds the changed pixels to
// n; returns the first pixel left to do.
__attribute__((target("avx2"))) int changedRowAvx2(const uchar* p, const uchar* q, int W, int t, float* o, int& n) {
  const __m256i tv = _mm256_set1_epi8(static_cast<char>(t)), zero = _mm256_setzero_si256();
  const __m256i one = _mm256_castps_si256(_mm256_set1_ps(1.0f));
  int u = 0;
  for (; u + 32 <= W; u += 32) {
    const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + u));
    const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + u));
    const __m256i d = _mm256_or_si256(_mm256_subs_epu8(a, b), _mm256_subs_epu8(b, a));  // |a - b|
    const __m256i same = _mm256_cmpeq_epi8(_mm256_subs_epu8(d, tv), zero);             // |a - b| <= t
    n += 32 - __builtin_popcount(static_cast<unsigned>(_mm256_movemask_epi8(same)));
    const __m128i lo = _mm256_castsi256_si128(same), hi = _mm256_extracti128_si256(same, 1);
    const __m128i parts[4] = {lo, _mm_srli_si128(lo, 8), hi, _mm_srli_si128(hi, 8)};
    for (int k = 0; k < 4; ++k)
      _mm256_storeu_ps(o + u + 8 * k, _mm256_castsi256_ps(_mm256_andnot_si256(_mm256_cvtepi8_epi32(parts[k]), one)));
  }
  return u;
}
bool cpuHasAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
}

// Half columns u/2 .. u/2 + 7 of maxPoolAtLeast2x2 as 32-bit masks, in order:
// the same max order as the 4-lane loop (std::max(a, b) is max_ps(b, a)).
__attribute__((target("avx2"))) inline __m256i pool8Avx2(const float* e0, const float* e1, __m256 t, int u) {
  const __m256 a0 = _mm256_loadu_ps(e0 + u), b0 = _mm256_loadu_ps(e0 + u + 8);
  const __m256 a1 = _mm256_loadu_ps(e1 + u), b1 = _mm256_loadu_ps(e1 + u + 8);
  // Odd and even columns, lanes in the order 0 1 4 5 | 2 3 6 7 of the half columns.
  const __m256 m0 = _mm256_max_ps(_mm256_shuffle_ps(a0, b0, 0xDD), _mm256_shuffle_ps(a0, b0, 0x88));
  const __m256 m1 = _mm256_max_ps(_mm256_shuffle_ps(a1, b1, 0xDD), _mm256_shuffle_ps(a1, b1, 0x88));
  const __m256i at = _mm256_castps_si256(_mm256_cmp_ps(_mm256_max_ps(m1, m0), t, _CMP_GE_OQ));
  return _mm256_permute4x64_epi64(at, 0xD8);
}

// A row of maxPoolAtLeast2x2, 16 half columns a step; returns the first half column left.
__attribute__((target("avx2"))) int poolRowAvx2(const float* e0, const float* e1, float thr, int W, uchar* d) {
  const __m256 t = _mm256_set1_ps(thr);
  int u2 = 0;
  for (; 2 * u2 + 32 <= W; u2 += 16) {
    const __m256i w = _mm256_permute4x64_epi64(
        _mm256_packs_epi32(pool8Avx2(e0, e1, t, 2 * u2), pool8Avx2(e0, e1, t, 2 * u2 + 16)), 0xD8);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(d + u2),
                     _mm_packs_epi16(_mm256_castsi256_si128(w), _mm256_extracti128_si256(w, 1)));
  }
  return u2;
}
#endif

}  // namespace

void maxPoolAtLeast2x2(const cv::Mat1f& src, float thr, cv::Mat1b& dst) {
  const int W = src.cols, H = src.rows, W2 = (W + 1) / 2, H2 = (H + 1) / 2;
  dst.create(H2, W2);
  for (int v2 = 0; v2 < H2; ++v2) {
    const float* e0 = src.ptr<float>(2 * v2);
    const float* e1 = src.ptr<float>(std::min(2 * v2 + 1, H - 1));
    uchar* d = dst.ptr<uchar>(v2);
    int u2 = 0;
#ifdef SIGHTLINE_KERNELS_AVX2
    if (cpuHasAvx2()) u2 = poolRowAvx2(e0, e1, thr, W, d);
#endif
#if CV_SIMD128
    // std::max(a, b) is (a < b ? b : a), which is _mm_max_ps(b, a) (b > a ? b : a)
    // for every input, NaN and signed zeros included: hence v_max(second, first).
    const cv::v_float32x4 t = cv::v_setall_f32(thr);
    // Four outputs of columns from u (no arrays of registers: GCC -O2 keeps those on the stack).
    const auto pool4 = [&](int u) {
      cv::v_float32x4 a0, b0, a1, b1;  // even and odd columns of both rows
      cv::v_load_deinterleave(e0 + u, a0, b0);
      cv::v_load_deinterleave(e1 + u, a1, b1);
      return cv::v_reinterpret_as_u32(cv::v_max(cv::v_max(b1, a1), cv::v_max(b0, a0)) >= t);
    };
    for (; 2 * u2 + 32 <= W; u2 += 16)
      cv::v_store(d + u2, cv::v_pack_b(pool4(2 * u2), pool4(2 * u2 + 8), pool4(2 * u2 + 16), pool4(2 * u2 + 24)));
#endif
    for (; u2 < W2; ++u2) {
      const int u = 2 * u2, uNext = std::min(u + 1, W - 1);
      const float m = std::max(std::max(e0[u], e0[uNext]), std::max(e1[u], e1[uNext]));
      d[u2] = m >= thr ? 255 : 0;
    }
  }
}

namespace {

// One full-resolution row against its half row's selection (0 / 0xFF per half
// column); returns how many it set.
int raiseRow(const uchar* sel, int halfCols, float thr, float* e, int W) {
  int n = 0, u = 0;
#if CV_SIMD128
  const cv::v_float32x4 t = cv::v_setall_f32(thr), one = cv::v_setall_f32(1.0f);
  cv::v_uint32x4 count = cv::v_setzero_u32();
  for (; u + 16 <= W && u / 2 + 8 <= halfCols; u += 16) {
    const cv::v_uint8x16 s = cv::v_load_low(sel + u / 2);
    cv::v_uint8x16 twice, unused;
    cv::v_zip(s, s, twice, unused);  // each half column for its two columns
    cv::v_uint16x8 w0, w1;
    cv::v_expand(twice, w0, w1);
    cv::v_uint32x4 q0, q1, q2, q3;
    cv::v_expand(w0, q0, q1);
    cv::v_expand(w1, q2, q3);
    const auto raise4 = [&](float* x4, const cv::v_uint32x4& q) {
      const cv::v_float32x4 x = cv::v_load(x4);
      const cv::v_float32x4 set = cv::v_reinterpret_as_f32(q != cv::v_setzero_u32()) & (x < t);
      count += cv::v_shr<31>(cv::v_reinterpret_as_u32(set));
      cv::v_store(x4, cv::v_select(set, one, x));
    };
    raise4(e + u, q0);
    raise4(e + u + 4, q1);
    raise4(e + u + 8, q2);
    raise4(e + u + 12, q3);
  }
  n = static_cast<int>(cv::v_reduce_sum(count));
#endif
  for (; u < W; ++u) {
    const int hu = std::min(u / 2, halfCols - 1);
    if (sel[hu] && e[u] < thr) {
      e[u] = 1.0f;
      ++n;
    }
  }
  return n;
}

}  // namespace

int raiseUnreachedFloor(const cv::Mat1b& floorHalf, const cv::Mat1b& reachedHalf, float thr, cv::Mat1f& map) {
  CV_Assert(floorHalf.size() == reachedHalf.size());
  if (floorHalf.empty()) return 0;
  const int Wh = floorHalf.cols;
  thread_local std::vector<uchar> sel;
  sel.resize(static_cast<size_t>(Wh));
  int n = 0, selRow = -1;
  bool any = false;
  for (int v = 0; v < map.rows; ++v) {
    const int hv = std::min(v / 2, floorHalf.rows - 1);
    if (hv != selRow) {  // floor not reached, per half column of this half row
      const uchar* f = floorHalf.ptr<uchar>(hv);
      const uchar* r = reachedHalf.ptr<uchar>(hv);
      uchar* s = sel.data();
      int k = 0;
      unsigned acc = 0;
#if CV_SIMD128
      const cv::v_uint8x16 zero = cv::v_setzero_u8();
      cv::v_uint8x16 vacc = zero;
      for (; k + 16 <= Wh; k += 16) {
        const cv::v_uint8x16 x = ~(cv::v_load(f + k) == zero) & (cv::v_load(r + k) == zero);
        cv::v_store(s + k, x);
        vacc |= x;
      }
      acc = static_cast<unsigned>(cv::v_signmask(vacc));
#endif
      for (; k < Wh; ++k) {
        s[k] = (f[k] && !r[k]) ? 0xFF : 0;
        acc |= s[k];
      }
      any = acc != 0;
      selRow = hv;
    }
    if (any) n += raiseRow(sel.data(), Wh, thr, map.ptr<float>(v), map.cols);
  }
  return n;
}

}  // namespace sightline

namespace sightline {

int changedPixels(const cv::Mat1b& a, const cv::Mat1b& b, double threshold, cv::Mat1f& out) {
  CV_Assert(a.size() == b.size());
  out.create(a.size());
  const int t = cvFloor(threshold);
  if (t < 0 || t >= 255) {  // threshold's own special case: every pixel, or none
    out.setTo(t < 0 ? 1.0f : 0.0f);
    return t < 0 ? static_cast<int>(a.total()) : 0;
  }
  int n = 0;
  for (int v = 0; v < a.rows; ++v) {
    const uchar* p = a.ptr<uchar>(v);
    const uchar* q = b.ptr<uchar>(v);
    float* o = out.ptr<float>(v);
    int u = 0;
#ifdef SIGHTLINE_KERNELS_AVX2
    if (cpuHasAvx2()) u = changedRowAvx2(p, q, a.cols, t, o, n);
#endif
#if CV_SIMD128
    const cv::v_uint8x16 tv = cv::v_setall_u8(static_cast<uchar>(t));
    const cv::v_uint32x4 one = cv::v_reinterpret_as_u32(cv::v_setall_f32(1.0f));
    // Changed pixels counted in 8-bit lanes (subtracting 0xFF wraps to adding one), emptied every 240 steps.
    cv::v_uint8x16 count = cv::v_setzero_u8();
    for (int steps = 0; u + 16 <= a.cols; u += 16) {
      const cv::v_uint8x16 changed = cv::v_absdiff(cv::v_load(p + u), cv::v_load(q + u)) > tv;  // 0xFF or 0
      count = cv::v_sub_wrap(count, changed);
      // Widen the 0xFF / 0 bytes to 32-bit lane masks by interleaving them with themselves.
      cv::v_uint8x16 b0, b1;
      cv::v_zip(changed, changed, b0, b1);
      cv::v_uint16x8 w0, w1, w2, w3;
      cv::v_zip(cv::v_reinterpret_as_u16(b0), cv::v_reinterpret_as_u16(b0), w0, w1);
      cv::v_zip(cv::v_reinterpret_as_u16(b1), cv::v_reinterpret_as_u16(b1), w2, w3);
      cv::v_store(o + u, cv::v_reinterpret_as_f32(cv::v_reinterpret_as_u32(w0) & one));
      cv::v_store(o + u + 4, cv::v_reinterpret_as_f32(cv::v_reinterpret_as_u32(w1) & one));
      cv::v_store(o + u + 8, cv::v_reinterpret_as_f32(cv::v_reinterpret_as_u32(w2) & one));
      cv::v_store(o + u + 12, cv::v_reinterpret_as_f32(cv::v_reinterpret_as_u32(w3) & one));
      if (++steps == 240 || u + 32 > a.cols) {
        cv::v_uint16x8 c0, c1;
        cv::v_expand(count, c0, c1);
        n += static_cast<int>(cv::v_reduce_sum(c0 + c1));
        count = cv::v_setzero_u8();
        steps = 0;
      }
    }
#endif
    for (; u < a.cols; ++u) {
      const bool changed = std::abs(p[u] - q[u]) > t;
      o[u] = changed ? 1.0f : 0.0f;
      n += changed;
    }
  }
  return n;
}

}  // namespace sightline
