// Row kernels of the colour detector's shadow test (colour_shadow.hpp): a
// plain loop each, and with AVX2 (checked at run time) 8 or 16 pixels at a
// time, bit for bit the same (integer sums; the float test in the plain loop's
// order of operations, no fused multiply-add).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "colour_shadow.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#include <immintrin.h>
#define SIGHTLINE_SHADOW_AVX2 1
#endif

namespace sightline::detail {
namespace {

inline bool any8(const uchar* p) {
  uint64_t w;
  std::memcpy(&w, p, 8);
  return w != 0;
}

#ifdef SIGHTLINE_SHADOW_AVX2
// Pairs of lanes (one half pixel's two columns) or-ed: byte i of kPairBytes[m] is 1
// when bit 2i or 2i + 1 of the mask m is set.
constexpr std::array<uint32_t, 256> kPairBytes = [] {
  std::array<uint32_t, 256> t{};
  for (unsigned m = 0; m < 256; ++m)
    for (unsigned i = 0; i < 4; ++i)
      if ((m >> (2 * i)) & 3u) t[m] |= 1u << (8 * i);
  return t;
}();

__attribute__((target("avx2"))) int evidenceAvx2(const float* e0, const float* e1, int pairs, uchar* c, int& any) {
  const __m256 zero = _mm256_setzero_ps();
  int u2 = 0;
  for (; u2 + 4 <= pairs; u2 += 4) {
    const __m256 a = _mm256_cmp_ps(_mm256_loadu_ps(e0 + 2 * u2), zero, _CMP_GT_OQ);
    const __m256 b = _mm256_cmp_ps(_mm256_loadu_ps(e1 + 2 * u2), zero, _CMP_GT_OQ);
    const int m = _mm256_movemask_ps(_mm256_or_ps(a, b));
    std::memcpy(c + u2, &kPairBytes[static_cast<size_t>(m)], 4);  // little-endian: byte i is half pixel u2 + i
    any |= m;
  }
  return u2;
}

__attribute__((target("avx2"))) int hsum3Avx2(const uchar* p, int n, ushort* h) {
  int i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m256i a = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i)));
    const __m256i b = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 3)));
    const __m256i c = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 6)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(h + i), _mm256_add_epi16(_mm256_add_epi16(a, b), c));
  }
  return i;
}

__attribute__((target("avx2"))) inline __m256i ld(const ushort* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

// (a + b + c + 4) / 9 for sums up to 9 * 255: the high half of times 7282 (exact below 2300).
__attribute__((target("avx2"))) int mean9Avx2(const ushort* a, const ushort* b, const ushort* c, int n, uchar* d) {
  const __m256i four = _mm256_set1_epi16(4), magic = _mm256_set1_epi16(7282);
  int i = 0;
  for (; i + 16 <= n; i += 16) {
    __m256i x = _mm256_add_epi16(_mm256_add_epi16(ld(a + i), ld(b + i)), _mm256_add_epi16(ld(c + i), four));
    x = _mm256_mulhi_epu16(x, magic);
    const __m128i lo = _mm256_castsi256_si128(x), hi = _mm256_extracti128_si256(x, 1);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(d + i), _mm_packus_epi16(lo, hi));
  }
  return i;
}

// Eight BGR pixels at q as 32-bit lanes per channel (reads 28 bytes, as lut_sum.cpp).
__attribute__((target("avx2"))) inline void load8(const uchar* q, __m256i& b, __m256i& g, __m256i& r) {
  const __m128i sb = _mm_setr_epi8(0, -1, -1, -1, 3, -1, -1, -1, 6, -1, -1, -1, 9, -1, -1, -1);
  const __m128i sg = _mm_setr_epi8(1, -1, -1, -1, 4, -1, -1, -1, 7, -1, -1, -1, 10, -1, -1, -1);
  const __m128i sr = _mm_setr_epi8(2, -1, -1, -1, 5, -1, -1, -1, 8, -1, -1, -1, 11, -1, -1, -1);
  const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q));
  const __m128i y = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 12));
  b = _mm256_set_m128i(_mm_shuffle_epi8(y, sb), _mm_shuffle_epi8(x, sb));
  g = _mm256_set_m128i(_mm_shuffle_epi8(y, sg), _mm_shuffle_epi8(x, sg));
  r = _mm256_set_m128i(_mm_shuffle_epi8(y, sr), _mm_shuffle_epi8(x, sr));
}

__attribute__((target("avx2"))) int candidatesAvx2(const uchar* q, int n, const ColourTest& t, uchar* cand,
                                                   ushort* S, int& any) {
  const __m256 lo = _mm256_set1_ps(t.lo), hi = _mm256_set1_ps(t.hi), one = _mm256_set1_ps(1.0f);
  const __m256 f0 = _mm256_set1_ps(t.share[0]), f1 = _mm256_set1_ps(t.share[1]), f2 = _mm256_set1_ps(t.share[2]);
  const __m256 chroma = _mm256_set1_ps(t.chroma), blue = _mm256_set1_ps(t.blue), noise = _mm256_set1_ps(t.noise);
  const __m256 half = _mm256_set1_ps(0.5f), zero = _mm256_setzero_ps(), sign = _mm256_set1_ps(-0.0f);
  int u = 0;
  for (; u + 10 <= n; u += 8) {
    __m256i b, g, r;
    load8(q + 3 * u, b, g, r);
    const __m256i si = _mm256_add_epi32(_mm256_add_epi32(b, g), r);
    const __m128i s16 = _mm_packus_epi32(_mm256_castsi256_si128(si), _mm256_extracti128_si256(si, 1));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(S + u), s16);
    if (!cand) continue;
    uint64_t c8;
    std::memcpy(&c8, cand + u, 8);
    if (!c8) continue;
    const __m256 s = _mm256_cvtepi32_ps(si);
    __m256 ok = _mm256_and_ps(_mm256_cmp_ps(s, one, _CMP_GE_OQ), _mm256_cmp_ps(s, lo, _CMP_GE_OQ));
    ok = _mm256_and_ps(ok, _mm256_cmp_ps(s, hi, _CMP_LE_OQ));
    __m256 d0 = _mm256_sub_ps(_mm256_cvtepi32_ps(b), _mm256_mul_ps(f0, s));
    __m256 d1 = _mm256_sub_ps(_mm256_cvtepi32_ps(g), _mm256_mul_ps(f1, s));
    __m256 d2 = _mm256_sub_ps(_mm256_cvtepi32_ps(r), _mm256_mul_ps(f2, s));
    const __m256 tint = _mm256_min_ps(_mm256_max_ps(d0, zero), _mm256_mul_ps(blue, s));
    d0 = _mm256_sub_ps(d0, tint);
    d1 = _mm256_add_ps(d1, _mm256_mul_ps(half, tint));
    d2 = _mm256_add_ps(d2, _mm256_mul_ps(half, tint));
    const __m256 tol = _mm256_add_ps(_mm256_mul_ps(chroma, s), noise);
    ok = _mm256_and_ps(ok, _mm256_cmp_ps(_mm256_andnot_ps(sign, d0), tol, _CMP_LE_OQ));
    ok = _mm256_and_ps(ok, _mm256_cmp_ps(_mm256_andnot_ps(sign, d1), tol, _CMP_LE_OQ));
    ok = _mm256_and_ps(ok, _mm256_cmp_ps(_mm256_andnot_ps(sign, d2), tol, _CMP_LE_OQ));
    const unsigned m = static_cast<unsigned>(_mm256_movemask_ps(ok));
    for (int i = 0; i < 8; ++i) {
      cand[u + i] = cand[u + i] && ((m >> i) & 1u) ? 255 : 0;
      any |= cand[u + i];
    }
  }
  return u;
}

__attribute__((target("avx2"))) inline __m256i ld8(const uchar* p) {
  return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

__attribute__((target("avx2"))) int columnSum3Avx2(const uchar* a, const uchar* b, const uchar* c, int n, ushort* h) {
  int i = 0;
  for (; i + 16 <= n; i += 16)
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(h + i), _mm256_add_epi16(_mm256_add_epi16(ld8(a + i), ld8(b + i)), ld8(c + i)));
  return i;
}

__attribute__((target("avx2"))) int deviationAvx2(const ushort* p, const uchar* g, int n, ushort* d) {
  const __m256i nine = _mm256_set1_epi16(9);
  int i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m256i s3 = _mm256_add_epi16(_mm256_add_epi16(ld(p + i), ld(p + i + 1)), ld(p + i + 2));
    const __m256i x = _mm256_sub_epi16(_mm256_mullo_epi16(ld8(g + i), nine), s3);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(d + i), _mm256_abs_epi16(x));
  }
  return i;
}

// Sums of seven neighbours: h[i] = p[i] + ... + p[i + 6].
__attribute__((target("avx2"))) int sum7Avx2(const ushort* p, int n, ushort* h) {
  int i = 0;
  for (; i + 16 <= n; i += 16) {
    __m256i s = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + i));
    for (int k = 1; k < 7; ++k) s = _mm256_add_epi16(s, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + i + k)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(h + i), s);
  }
  return i;
}

__attribute__((target("avx2"))) int textureAvx2(const ushort* const* hd, const ushort* const* hg, int n,
                                                const uchar* need, float* t) {
  const __m256 k441 = _mm256_set1_ps(441.0f), k49 = _mm256_set1_ps(49.0f), two = _mm256_set1_ps(2.0f);
  int u = 0;
  for (; u + 8 <= n; u += 8) {
    if (need && !any8(need + u)) continue;
    __m256i sd = _mm256_setzero_si256(), sg = _mm256_setzero_si256();
    for (int i = 0; i < 7; ++i) {
      sd = _mm256_add_epi32(sd, _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(hd[i] + u))));
      sg = _mm256_add_epi32(sg, _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(hg[i] + u))));
    }
    const __m256 b = _mm256_max_ps(_mm256_div_ps(_mm256_cvtepi32_ps(sg), k49), two);
    _mm256_storeu_ps(t + u, _mm256_div_ps(_mm256_div_ps(_mm256_cvtepi32_ps(sd), k441), b));
  }
  return u;
}
#endif

bool avx2(bool allowed) {
#ifdef SIGHTLINE_SHADOW_AVX2
  static const bool have = __builtin_cpu_supports("avx2");
  return allowed && have;
#else
  (void)allowed;
  return false;
#endif
}

}  // namespace

bool shadowRowsUseAvx2() { return avx2(true); }

int evidenceRow(const float* e0, const float* e1, int pairs, uchar* c, bool simd) {
  int any = 0, u2 = 0;
#ifdef SIGHTLINE_SHADOW_AVX2
  if (avx2(simd)) u2 = evidenceAvx2(e0, e1, pairs, c, any);
#endif
  for (; u2 < pairs; ++u2) {
    const int u = 2 * u2;
    const int ev = (e0[u] > 0) | (e0[u + 1] > 0) | (e1[u] > 0) | (e1[u + 1] > 0);
    c[u2] = static_cast<uchar>(ev);
    any |= ev;
  }
  return any;
}

void hsum3Row(const uchar* p, int n, ushort* h, bool simd) {
  int i = 0;
#ifdef SIGHTLINE_SHADOW_AVX2
  if (avx2(simd)) i = hsum3Avx2(p, n, h);
#endif
  for (; i < n; ++i) h[i] = static_cast<ushort>(p[i] + p[i + 3] + p[i + 6]);
}

void mean9Row(const ushort* a, const ushort* b, const ushort* c, int n, uchar* d, bool simd) {
  int i = 0;
#ifdef SIGHTLINE_SHADOW_AVX2
  if (avx2(simd)) i = mean9Avx2(a, b, c, n, d);
#endif
  for (; i < n; ++i) d[i] = static_cast<uchar>((a[i] + b[i] + c[i] + 4) / 9);  // x / 9 is never half way
}

int candidateRow(const uchar* q, int n, const ColourTest& t, uchar* cand, ushort* S, bool simd) {
  int any = 0, u = 0;
#ifdef SIGHTLINE_SHADOW_AVX2
  if (avx2(simd)) u = candidatesAvx2(q, n, t, cand, S, any);
#endif
  for (; u < n; ++u) {
    S[u] = static_cast<ushort>(q[3 * u] + q[3 * u + 1] + q[3 * u + 2]);
    if (!cand || !cand[u]) continue;
    cand[u] = t.pass(q[3 * u], q[3 * u + 1], q[3 * u + 2]) ? 255 : 0;
    any |= cand[u];
  }
  return any;
}

void columnSum3Row(const uchar* a, const uchar* b, const uchar* c, int n, ushort* h, bool simd) {
  int i = 0;
#ifdef SIGHTLINE_SHADOW_AVX2
  if (avx2(simd)) i = columnSum3Avx2(a, b, c, n, h);
#endif
  for (; i < n; ++i) h[i] = static_cast<ushort>(a[i] + b[i] + c[i]);
}

void deviationRow(const ushort* p, const uchar* g, int n, ushort* d, bool simd) {
  int i = 0;
#ifdef SIGHTLINE_SHADOW_AVX2
  if (avx2(simd)) i = deviationAvx2(p, g, n, d);
#endif
  for (; i < n; ++i) d[i] = static_cast<ushort>(std::abs(9 * g[i] - (p[i] + p[i + 1] + p[i + 2])));
}

void sum7Row(const ushort* p, int n, ushort* h, bool simd) {
  int i = 0;
#ifdef SIGHTLINE_SHADOW_AVX2
  if (avx2(simd)) i = sum7Avx2(p, n, h);
#endif
  for (; i < n; ++i) h[i] = static_cast<ushort>(p[i] + p[i + 1] + p[i + 2] + p[i + 3] + p[i + 4] + p[i + 5] + p[i + 6]);
}

void textureRow(const ushort* const* hd, const ushort* const* hg, int n, const uchar* need, float* t, bool simd) {
  int u = 0;
#ifdef SIGHTLINE_SHADOW_AVX2
  if (avx2(simd)) u = textureAvx2(hd, hg, n, need, t);
#endif
  for (; u < n; ++u) {
    if (need && !need[u]) continue;
    int sd = 0, sg = 0;
    for (int i = 0; i < 7; ++i) sd += hd[i][u], sg += hg[i][u];
    t[u] = (static_cast<float>(sd) / 441.0f) / std::max(static_cast<float>(sg) / 49.0f, 2.0f);
  }
}

}  // namespace sightline::detail
