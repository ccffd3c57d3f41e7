// The edge method's kernels (edge_kernels.hpp): Canny, pyrDown and the 3x3
// Gaussian blur of 8-bit images, the pixels of OpenCV's calls to the bit;
// AVX2 where the CPU has it (checked at run time), OpenCV's 4-lane intrinsics
// for the rest of a row and otherwise.
#include "edge_kernels.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <vector>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#endif

namespace sightline {
namespace {

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SIGHTLINE_EDGE_KERNELS_AVX2 1
bool avx2Allowed = true;  // allowEdgeKernelsAvx2 (tests)
bool cpuHasAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2 && avx2Allowed;
}
#define SIGHTLINE_AVX2_FN __attribute__((target("avx2"))) inline
SIGHTLINE_AVX2_FN __m256i load32(const void* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
// 16-bit lanes (at most 255) of a and b as 32 bytes in order.
SIGHTLINE_AVX2_FN void storePacked32(uchar* d, __m256i a, __m256i b) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(d), _mm256_permute4x64_epi64(_mm256_packus_epi16(a, b), 0xD8));
}
// pyrRowSums' vector loop, 16 outputs a step; returns the first output left.
SIGHTLINE_AVX2_FN int pyrRowSumsAvx2(const uchar* p, int W2, ushort* out) {
  const __m256i low = _mm256_set1_epi16(0x00FF);
  int x = 0;
  for (; x + 16 <= W2; x += 16) {
    const __m256i l = load32(p + 2 * x - 2), c = load32(p + 2 * x), r = load32(p + 2 * x + 2);
    const __m256i e0 = _mm256_and_si256(c, low), o0 = _mm256_srli_epi16(c, 8), o1 = _mm256_srli_epi16(l, 8);
    const __m256i sum = _mm256_add_epi16(
        _mm256_add_epi16(_mm256_add_epi16(_mm256_and_si256(l, low), _mm256_and_si256(r, low)),
                         _mm256_slli_epi16(_mm256_add_epi16(o1, o0), 2)),
        _mm256_add_epi16(_mm256_slli_epi16(e0, 2), _mm256_slli_epi16(e0, 1)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), sum);
  }
  return x;
}
// pyrDownEven's vertical [1 4 6 4 1] of the five row sums at 16 outputs from `at`, rounded.
SIGHTLINE_AVX2_FN __m256i pyrColumn16(const ushort* const* r, int at) {
  const __m256i c = load32(r[2] + at);
  const __m256i s = _mm256_add_epi16(_mm256_add_epi16(load32(r[0] + at), load32(r[4] + at)),
                                     _mm256_slli_epi16(_mm256_add_epi16(load32(r[1] + at), load32(r[3] + at)), 2));
  return _mm256_srli_epi16(_mm256_add_epi16(_mm256_add_epi16(s, _mm256_slli_epi16(c, 2)),
                                            _mm256_add_epi16(_mm256_slli_epi16(c, 1), _mm256_set1_epi16(128))),
                           8);
}
// 32 outputs a step; returns the first left.
SIGHTLINE_AVX2_FN int pyrColumnsAvx2(const ushort* const* r, int W2, uchar* d) {
  int x = 0;
  for (; x + 32 <= W2; x += 32) storePacked32(d + x, pyrColumn16(r, x), pyrColumn16(r, x + 16));
  return x;
}
// 16 bytes as 16-bit lanes.
SIGHTLINE_AVX2_FN __m256i widen16(const uchar* x) {
  return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(x)));
}
// blur3's vertical [1 2 1] sums (a + 2b + c) of 16 columns a step; returns the first left.
SIGHTLINE_AVX2_FN int blurColumnsAvx2(const uchar* a, const uchar* b, const uchar* c, int W, ushort* vs) {
  int j = 0;
  for (; j + 16 <= W; j += 16) {
    const __m256i m = widen16(b + j);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(vs + j),
                        _mm256_add_epi16(_mm256_add_epi16(widen16(a + j), widen16(c + j)), _mm256_add_epi16(m, m)));
  }
  return j;
}
// blur3's horizontal [1 2 1] of the sums, (S + 8) >> 4, 32 pixels a step (vs[-1] and vs[W] set).
SIGHTLINE_AVX2_FN __m256i blurRow16(const ushort* vs, int at) {
  const __m256i m = load32(vs + at);
  return _mm256_srli_epi16(_mm256_add_epi16(_mm256_add_epi16(load32(vs + at - 1), load32(vs + at + 1)),
                                            _mm256_add_epi16(_mm256_add_epi16(m, m), _mm256_set1_epi16(8))),
                           4);
}
SIGHTLINE_AVX2_FN int blurRowAvx2(const ushort* vs, int W, uchar* d) {
  int j = 0;
  for (; j + 32 <= W; j += 32) storePacked32(d + j, blurRow16(vs, j), blurRow16(vs, j + 16));
  return j;
}
// sobelRow's vertical passes, 16 columns a step: v = a + 2b + c, d = c - a
// (OpenCV's 16-bit + and - saturate; these values never reach the limits).
SIGHTLINE_AVX2_FN int sobelColumnsAvx2(const uchar* a, const uchar* b, const uchar* c, int W, short* v, short* d) {
  int j = 0;
  for (; j + 16 <= W; j += 16) {
    const __m256i a16 = widen16(a + j), b16 = widen16(b + j), c16 = widen16(c + j);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(v + j),
                        _mm256_adds_epu16(_mm256_adds_epu16(_mm256_adds_epu16(a16, b16), b16), c16));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(d + j), _mm256_subs_epi16(c16, a16));
  }
  return j;
}
// sobelRow's horizontal passes, 16 columns a step: dx, dy and m = |dx| + |dy| (at mag + 1).
SIGHTLINE_AVX2_FN int sobelRowsAvx2(const short* v, const short* d, int W, short* dx, short* dy, short* mag) {
  int j = 0;
  for (; j + 16 <= W; j += 16) {
    const __m256i gx = _mm256_subs_epi16(load32(v + j + 1), load32(v + j - 1));
    const __m256i dc = load32(d + j);
    const __m256i gy = _mm256_adds_epi16(_mm256_adds_epi16(_mm256_adds_epi16(load32(d + j - 1), dc), dc), load32(d + j + 1));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dx + j), gx);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dy + j), gy);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(mag + 1 + j),
                        _mm256_adds_epu16(_mm256_abs_epi16(gx), _mm256_abs_epi16(gy)));
  }
  return j;
}
#endif

void pyrRowSums(const uchar* s, int W, PyrScratch& ps, ushort* out) {
  uchar* p = ps.padded.data() + 2;
  std::memcpy(p, s, static_cast<size_t>(W));
  p[-2] = s[2], p[-1] = s[1], p[W] = s[W - 2], p[W + 1] = s[W - 3];
  const int W2 = W / 2;
  int x = 0;
#ifdef SIGHTLINE_EDGE_KERNELS_AVX2
  if (cpuHasAvx2()) x = pyrRowSumsAvx2(p, W2, out);
#endif
#if CV_SIMD128
  const cv::v_uint16x8 low = cv::v_setall_u16(0x00FF);
  for (; x + 8 <= W2; x += 8) {  // 8 outputs: the even and odd pixels are the low and high bytes of 16-bit lanes
    const cv::v_uint16x8 l = cv::v_reinterpret_as_u16(cv::v_load(p + 2 * x - 2));
    const cv::v_uint16x8 c = cv::v_reinterpret_as_u16(cv::v_load(p + 2 * x));
    const cv::v_uint16x8 r = cv::v_reinterpret_as_u16(cv::v_load(p + 2 * x + 2));
    const cv::v_uint16x8 e0 = c & low, o0 = c >> 8, o1 = l >> 8;
    cv::v_store(out + x, (l & low) + (r & low) + ((o1 + o0) << 2) + (e0 << 2) + (e0 << 1));
  }
#endif
  for (; x < W2; ++x)
    out[x] = static_cast<ushort>(p[2 * x - 2] + p[2 * x + 2] + 4 * (p[2 * x - 1] + p[2 * x + 1]) + 6 * p[2 * x]);
}

}  // namespace

void pyrDownEven(const cv::Mat& src, cv::Mat& dst, PyrScratch& ps) {
  const int W = src.cols, H = src.rows;
  if (src.type() != CV_8UC1 || W % 2 || H % 2 || W < 4 || H < 4) {
    cv::pyrDown(src, dst);
    return;
  }
  const int W2 = W / 2, H2 = H / 2;
  dst.create(H2, W2, CV_8UC1);
  ps.padded.resize(static_cast<size_t>(W) + 32);
  for (auto& r : ps.sums) r.resize(static_cast<size_t>(W2));
  const auto reflect = [H](int v) { return v < 0 ? -v : v >= H ? 2 * H - 2 - v : v; };
  int have = -3;  // highest source row whose sums are in the ring (row v in sums[(v + 2) % 5])
  for (int y = 0; y < H2; ++y) {
    for (int v = std::max(have + 1, 2 * y - 2); v <= 2 * y + 2; ++v)
      pyrRowSums(src.ptr<uchar>(reflect(v)), W, ps, ps.sums[(v + 2) % 5].data());
    have = 2 * y + 2;
    const ushort* r[5];
    for (int k = 0; k < 5; ++k) r[k] = ps.sums[(2 * y + k) % 5].data();  // source rows 2y - 2 .. 2y + 2
    uchar* d = dst.ptr<uchar>(y);
    int x = 0;
#ifdef SIGHTLINE_EDGE_KERNELS_AVX2
    if (cpuHasAvx2()) x = pyrColumnsAvx2(r, W2, d);
#endif
#if CV_SIMD128
    const cv::v_uint16x8 half = cv::v_setall_u16(128);
    for (; x + 16 <= W2; x += 16) {
      const auto col = [&](int at) {
        const cv::v_uint16x8 c = cv::v_load(r[2] + at);
        return (cv::v_load(r[0] + at) + cv::v_load(r[4] + at) + ((cv::v_load(r[1] + at) + cv::v_load(r[3] + at)) << 2) +
                (c << 2) + (c << 1) + half) >> 8;
      };
      cv::v_store(d + x, cv::v_pack(col(x), col(x + 8)));
    }
#endif
    for (; x < W2; ++x) d[x] = static_cast<uchar>((r[0][x] + r[4][x] + 4 * (r[1][x] + r[3][x]) + 6 * r[2][x] + 128) >> 8);
  }
}

// cv::GaussianBlur(src, dst, {3, 3}, 0, 0, BORDER_REPLICATE) of an 8-bit
// image to the bit: OpenCV's fixed-point [1 2 1] / 4 both ways rounds once,
// (S + 8) >> 4 of the integer sum S; here in 16-bit lanes (S <= 16 * 255),
// with its row buffer kept.
void blur3(const cv::Mat& src, cv::Mat& dst, std::vector<ushort>& vbuf) {
  const int W = src.cols, H = src.rows;
  dst.create(H, W, CV_8UC1);
  vbuf.resize(static_cast<size_t>(W) + 2);
  ushort* vs = vbuf.data() + 1;
  for (int i = 0; i < H; ++i) {
    const uchar* a = src.ptr<uchar>(std::max(i - 1, 0));
    const uchar* b = src.ptr<uchar>(i);
    const uchar* c = src.ptr<uchar>(std::min(i + 1, H - 1));
    int j = 0;
#ifdef SIGHTLINE_EDGE_KERNELS_AVX2
    const bool avx2 = cpuHasAvx2();
    if (avx2) j = blurColumnsAvx2(a, b, c, W, vs);
#endif
#if CV_SIMD128
    for (; j + 16 <= W; j += 16) {
      cv::v_uint16x8 a0, a1, b0, b1, c0, c1;
      cv::v_expand(cv::v_load(a + j), a0, a1);
      cv::v_expand(cv::v_load(b + j), b0, b1);
      cv::v_expand(cv::v_load(c + j), c0, c1);
      cv::v_store(vs + j, a0 + b0 + b0 + c0);
      cv::v_store(vs + j + 8, a1 + b1 + b1 + c1);
    }
#endif
    for (; j < W; ++j) vs[j] = static_cast<ushort>(a[j] + 2 * b[j] + c[j]);
    vs[-1] = vs[0], vs[W] = vs[W - 1];
    uchar* d = dst.ptr<uchar>(i);
    j = 0;
#ifdef SIGHTLINE_EDGE_KERNELS_AVX2
    if (avx2) j = blurRowAvx2(vs, W, d);
#endif
#if CV_SIMD128
    const cv::v_uint16x8 eight = cv::v_setall_u16(8);
    for (; j + 16 <= W; j += 16) {
      const auto px = [&](int at) {
        const cv::v_uint16x8 m = cv::v_load(vs + at);
        return (cv::v_load(vs + at - 1) + m + m + cv::v_load(vs + at + 1) + eight) >> 4;
      };
      cv::v_store(d + j, cv::v_pack(px(j), px(j + 8)));
    }
#endif
    for (; j < W; ++j) d[j] = static_cast<uchar>((vs[j - 1] + 2 * vs[j] + vs[j + 1] + 8) >> 4);
  }
}

namespace {

constexpr int kTg22 = 13573;  // tan(22.5 deg) * 2^15, rounded

// dx, dy (columns 0..W-1) and m (columns -1..W, offset 1) of row i.
void sobelRow(const cv::Mat1b& src, int i, CannyScratch& s, short* dx, short* dy, short* mag) {
  const int W = src.cols, H = src.rows;
  const uchar* a = src.ptr<uchar>(std::max(i - 1, 0));
  const uchar* b = src.ptr<uchar>(i);
  const uchar* c = src.ptr<uchar>(std::min(i + 1, H - 1));
  short* v = s.v.data() + 1;
  short* d = s.d.data() + 1;
  int j = 0;
#ifdef SIGHTLINE_EDGE_KERNELS_AVX2
  const bool avx2 = cpuHasAvx2();
  if (avx2) j = sobelColumnsAvx2(a, b, c, W, v, d);
#endif
#if CV_SIMD128
  for (; j + 16 <= W; j += 16) {
    cv::v_uint16x8 a0, a1, b0, b1, c0, c1;
    cv::v_expand(cv::v_load(a + j), a0, a1);
    cv::v_expand(cv::v_load(b + j), b0, b1);
    cv::v_expand(cv::v_load(c + j), c0, c1);
    cv::v_store(v + j, cv::v_reinterpret_as_s16(a0 + b0 + b0 + c0));
    cv::v_store(v + j + 8, cv::v_reinterpret_as_s16(a1 + b1 + b1 + c1));
    cv::v_store(d + j, cv::v_reinterpret_as_s16(c0) - cv::v_reinterpret_as_s16(a0));
    cv::v_store(d + j + 8, cv::v_reinterpret_as_s16(c1) - cv::v_reinterpret_as_s16(a1));
  }
#endif
  for (; j < W; ++j) {
    v[j] = static_cast<short>(a[j] + 2 * b[j] + c[j]);
    d[j] = static_cast<short>(c[j] - a[j]);
  }
  v[-1] = v[0], v[W] = v[W - 1];  // replicated columns
  d[-1] = d[0], d[W] = d[W - 1];
  mag[0] = mag[W + 1] = 0;
  j = 0;
#ifdef SIGHTLINE_EDGE_KERNELS_AVX2
  if (avx2) j = sobelRowsAvx2(v, d, W, dx, dy, mag);
#endif
#if CV_SIMD128
  for (; j + 8 <= W; j += 8) {
    const cv::v_int16x8 gx = cv::v_load(v + j + 1) - cv::v_load(v + j - 1);
    const cv::v_int16x8 dc = cv::v_load(d + j);
    const cv::v_int16x8 gy = cv::v_load(d + j - 1) + dc + dc + cv::v_load(d + j + 1);
    cv::v_store(dx + j, gx);
    cv::v_store(dy + j, gy);
    cv::v_store(mag + 1 + j, cv::v_reinterpret_as_s16(cv::v_abs(gx) + cv::v_abs(gy)));  // <= 2040
  }
#endif
  for (; j < W; ++j) {
    dx[j] = static_cast<short>(v[j + 1] - v[j - 1]);
    dy[j] = static_cast<short>(d[j - 1] + 2 * d[j] + d[j + 1]);
    mag[1 + j] = static_cast<short>(std::abs(dx[j]) + std::abs(dy[j]));
  }
}

// Non-maximum suppression of pixel k of a row (m its magnitude above low; p,
// a, n the m rows above, at and below, offset 1): whether it is a local maximum.
inline bool localMax(int m, int xs, int ys, const short* p, const short* a, const short* n, int k) {
  const int x = std::abs(xs), y = std::abs(ys) << 15, tg22x = x * kTg22;
  if (y < tg22x) return m > a[k - 1] && m >= a[k + 1];
  if (y > tg22x + (x << 16)) return m > p[k] && m >= n[k];
  const int sgn = (xs ^ ys) < 0 ? -1 : 1;
  return m > p[k - sgn] && m > n[k + sgn];
}

#if CV_SIMD128
// localMax and the thresholds for 8 pixels from column j: the map entries (1,
// 0 or 2) and the strong pixels pushed.
inline void suppress8(int j, const cv::v_int16x8& lowv, const cv::v_int16x8& highv, const short* dx, const short* dy,
                      const short* p, const short* a, const short* n, uchar* map, uchar**& stack) {
  const cv::v_int16x8 m = cv::v_load(a + j);
  const cv::v_int16x8 one = cv::v_setall_s16(1);
  const cv::v_int16x8 above = m > lowv;
  if (cv::v_signmask(above) == 0) {
    cv::v_pack_u_store(map + j, one);
    return;
  }
  const cv::v_int16x8 gx = cv::v_load(dx + j), gy = cv::v_load(dy + j);
  const cv::v_uint16x8 ax = cv::v_abs(gx);
  cv::v_uint32x4 x0, x1, y0, y1, t0, t1;
  cv::v_expand(ax, x0, x1);
  cv::v_expand(cv::v_abs(gy), y0, y1);
  cv::v_mul_expand(ax, cv::v_setall_u16(static_cast<ushort>(kTg22)), t0, t1);  // tg22x
  const auto s32 = [](const cv::v_uint32x4& v) { return cv::v_reinterpret_as_s32(v); };  // all below 2^31
  const cv::v_int32x4 ys0 = s32(y0 << 15), ys1 = s32(y1 << 15);
  const cv::v_int16x8 horizontal = cv::v_pack(ys0 < s32(t0), ys1 < s32(t1));
  const cv::v_int16x8 vertical = cv::v_pack(ys0 > s32(t0 + (x0 << 16)), ys1 > s32(t1 + (x1 << 16)));
  const cv::v_int16x8 negative = (gx ^ gy) < cv::v_setzero_s16();  // s = -1
  const cv::v_int16x8 alongH = (m > cv::v_load(a + j - 1)) & ~(cv::v_load(a + j + 1) > m);
  const cv::v_int16x8 alongV = (m > cv::v_load(p + j)) & ~(cv::v_load(n + j) > m);
  const cv::v_int16x8 diagPos = (m > cv::v_load(p + j - 1)) & (m > cv::v_load(n + j + 1));
  const cv::v_int16x8 diagNeg = (m > cv::v_load(p + j + 1)) & (m > cv::v_load(n + j - 1));
  const cv::v_int16x8 peak =
      cv::v_select(horizontal, alongH, cv::v_select(vertical, alongV, cv::v_select(negative, diagNeg, diagPos)));
  const cv::v_int16x8 cand = above & peak, strong = cand & (m > highv);
  cv::v_pack_u_store(map + j, (~cand & one) | (strong & cv::v_setall_s16(2)));
  for (unsigned bits = static_cast<unsigned>(cv::v_signmask(strong)); bits; bits &= bits - 1)
    *stack++ = map + j + std::countr_zero(bits);
}
#endif

#ifdef SIGHTLINE_EDGE_KERNELS_AVX2
SIGHTLINE_AVX2_FN __m256i ld16(const short* x) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(x)); }
SIGHTLINE_AVX2_FN __m256i gt16(__m256i x, __m256i y) { return _mm256_cmpgt_epi16(x, y); }
// 16-bit lanes of 0, 1 or 2 stored as 16 bytes.
SIGHTLINE_AVX2_FN void storeBytes16(uchar* d, __m256i v) {
  _mm_storeu_si128(reinterpret_cast<__m128i*>(d),
                   _mm_packus_epi16(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1)));
}
// localMax's direction tests on eight pixels in 32-bit lanes (x = |dx|,
// y = |dy|, t = x * kTg22; all below 2^31, so signed compares).
SIGHTLINE_AVX2_FN void directionTests(__m256i x, __m256i y, __m256i t, __m256i& horizontal, __m256i& vertical) {
  const __m256i ys = _mm256_slli_epi32(y, 15);
  horizontal = _mm256_cmpgt_epi32(t, ys);
  vertical = _mm256_cmpgt_epi32(ys, _mm256_add_epi32(t, _mm256_slli_epi32(x, 16)));
}

// suppress8 for 16 pixels from column j with AVX2: the same tests lane for
// lane. The 32-bit products and shifts are unpacked per 128-bit lane (pixels
// 0-3 and 8-11, then 4-7 and 12-15), which the signed pack puts back in order.
SIGHTLINE_AVX2_FN void suppress16Avx2(int j, short low, short high, const short* dx, const short* dy, const short* p,
                                      const short* a, const short* n, uchar* map, uchar**& stack) {
  const __m256i m = ld16(a + j), one = _mm256_set1_epi16(1);
  const __m256i above = gt16(m, _mm256_set1_epi16(low));
  if (_mm256_movemask_epi8(above) == 0) {
    storeBytes16(map + j, one);
    return;
  }
  const __m256i gx = ld16(dx + j), gy = ld16(dy + j), zero = _mm256_setzero_si256();
  const __m256i ax = _mm256_abs_epi16(gx), ay = _mm256_abs_epi16(gy), k = _mm256_set1_epi16(kTg22);
  const __m256i pl = _mm256_mullo_epi16(ax, k), ph = _mm256_mulhi_epu16(ax, k);
  __m256i h0, v0, h1, v1;
  directionTests(_mm256_unpacklo_epi16(ax, zero), _mm256_unpacklo_epi16(ay, zero), _mm256_unpacklo_epi16(pl, ph), h0,
                 v0);
  directionTests(_mm256_unpackhi_epi16(ax, zero), _mm256_unpackhi_epi16(ay, zero), _mm256_unpackhi_epi16(pl, ph), h1,
                 v1);
  const __m256i horizontal = _mm256_packs_epi32(h0, h1), vertical = _mm256_packs_epi32(v0, v1);
  const __m256i negative = gt16(zero, _mm256_xor_si256(gx, gy));
  const __m256i alongH = _mm256_andnot_si256(gt16(ld16(a + j + 1), m), gt16(m, ld16(a + j - 1)));
  const __m256i alongV = _mm256_andnot_si256(gt16(ld16(n + j), m), gt16(m, ld16(p + j)));
  const __m256i diagPos = _mm256_and_si256(gt16(m, ld16(p + j - 1)), gt16(m, ld16(n + j + 1)));
  const __m256i diagNeg = _mm256_and_si256(gt16(m, ld16(p + j + 1)), gt16(m, ld16(n + j - 1)));
  // blendv(b, a, mask) = mask ? a : b, as v_select(mask, a, b).
  const __m256i peak = _mm256_blendv_epi8(
      _mm256_blendv_epi8(_mm256_blendv_epi8(diagPos, diagNeg, negative), alongV, vertical), alongH, horizontal);
  const __m256i cand = _mm256_and_si256(above, peak);
  const __m256i strong = _mm256_and_si256(cand, gt16(m, _mm256_set1_epi16(high)));
  storeBytes16(map + j, _mm256_or_si256(_mm256_andnot_si256(cand, one), _mm256_and_si256(strong, _mm256_set1_epi16(2))));
  const __m128i strongBytes = _mm_packs_epi16(_mm256_castsi256_si128(strong), _mm256_extracti128_si256(strong, 1));
  for (unsigned bits = static_cast<unsigned>(_mm_movemask_epi8(strongBytes)); bits; bits &= bits - 1)
    *stack++ = map + j + std::countr_zero(bits);
}
#endif

// Row r's map entries from its gradient (dx, dy) and the three m rows
// (offset 1: p[-1], a[-1], n[-1] are the zero border).
void suppressRow(int W, int low, int high, const short* dx, const short* dy, const short* p, const short* a,
                 const short* n, uchar* map, uchar**& stack) {
  int j = 0;
#ifdef SIGHTLINE_EDGE_KERNELS_AVX2
  if (cpuHasAvx2())
    for (; j + 16 <= W; j += 16)
      suppress16Avx2(j, static_cast<short>(std::clamp(low, -32768, 32767)),
                     static_cast<short>(std::clamp(high, -32768, 32767)), dx, dy, p, a, n, map, stack);
#endif
#if CV_SIMD128
  const cv::v_int16x8 lowv = cv::v_setall_s16(static_cast<short>(std::clamp(low, -32768, 32767)));
  const cv::v_int16x8 highv = cv::v_setall_s16(static_cast<short>(std::clamp(high, -32768, 32767)));
  for (; j + 8 <= W; j += 8) suppress8(j, lowv, highv, dx, dy, p, a, n, map, stack);
#endif
  for (; j < W; ++j) {
    const int m = a[j];
    map[j] = 1;
    if (m <= low || !localMax(m, dx[j], dy[j], p, a, n, j)) continue;
    map[j] = m > high ? 2 : 0;
    if (m > high) *stack++ = map + j;
  }
}

}  // namespace

void cannyL1(const cv::Mat1b& src, double lo, double hi, cv::Mat1b& edges, CannyScratch& s) {
  if (lo > hi) std::swap(lo, hi);
  const int low = cvFloor(lo), high = cvFloor(hi);
  const int W = src.cols, H = src.rows;
  edges.create(H, W);
  if (W == 0 || H == 0) return;
  const size_t step = static_cast<size_t>(W) + 2;
  s.v.resize(step);
  s.d.resize(step);
  for (auto& r : s.rows) r.resize(4 * step);  // dx, dy (W each), m (W + 2)
  s.zeros.assign(step, 0);
  s.map.resize(step * (H + 2));
  std::memset(s.map.data(), 1, step);
  std::memset(s.map.data() + step * (H + 1), 1, step);
  // Every pixel is pushed at most once (strong, or a candidate when first
  // reached), so a stack of W x H entries never overflows; sized once.
  s.stack.resize(static_cast<size_t>(W) * H);
  uchar** top = s.stack.data();
  const auto dxOf = [&](int r) { return s.rows[r % 3].data(); };
  const auto dyOf = [&](int r) { return s.rows[r % 3].data() + step; };
  const auto magOf = [&](int r) { return r < 0 || r >= H ? s.zeros.data() : s.rows[r % 3].data() + 2 * step; };
  for (int i = 0; i <= H; ++i) {
    if (i < H) sobelRow(src, i, s, dxOf(i), dyOf(i), magOf(i));
    if (i == 0) continue;
    const int r = i - 1;  // all three m rows of r are known
    uchar* row = s.map.data() + step * (r + 1);
    row[0] = row[W + 1] = 1;
    suppressRow(W, low, high, dxOf(r), dyOf(r), magOf(r - 1) + 1, magOf(r) + 1, magOf(r + 1) + 1, row + 1, top);
  }
  // Hysteresis: candidates reached from a strong pixel become edges.
  const std::ptrdiff_t ms = static_cast<std::ptrdiff_t>(step);
  // The eight neighbours written out (a loop over an offset table cost a third of the work).
  const auto reach = [&top](uchar* q) {
    if (!*q) *q = 2, *top++ = q;
  };
  for (uchar** const bottom = s.stack.data(); top != bottom;) {
    uchar* m = *--top;
    reach(m - ms - 1);
    reach(m - ms);
    reach(m - ms + 1);
    reach(m - 1);
    reach(m + 1);
    reach(m + ms - 1);
    reach(m + ms);
    reach(m + ms + 1);
  }
  for (int r = 0; r < H; ++r) {
    const uchar* m = s.map.data() + step * (r + 1) + 1;
    uchar* e = edges.ptr<uchar>(r);
    int j = 0;
#if CV_SIMD128
    for (; j + 16 <= W; j += 16) cv::v_store(e + j, cv::v_load(m + j) == cv::v_setall_u8(2));
#endif
    for (; j < W; ++j) e[j] = m[j] == 2 ? 255 : 0;
  }
}


void allowEdgeKernelsAvx2(bool on) {
#ifdef SIGHTLINE_EDGE_KERNELS_AVX2
  avx2Allowed = on;
#else
  (void)on;
#endif
}

}  // namespace sightline
