#pragma once
// Four floats at once (SSE2, the x86-64 baseline) for the renderer's floor
// shading. Each operation is the same IEEE single-precision operation as the
// scalar code does per pixel (no FMA, no reciprocal approximations), so a
// formula written with F4 gives, lane by lane, the bits the scalar formula gives
// — the vectorised floor path is bit-identical to the per-pixel one
// (tests/unit/sim/test_renderer_lanes.cpp). Elsewhere a portable fallback.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#define SL_LANES_SSE2 1
#endif

namespace sightline::sim::render {

#if SL_LANES_SSE2
struct I4 {
  __m128i v;
  static I4 splat(std::int32_t x) { return {_mm_set1_epi32(x)}; }
  friend I4 operator+(I4 a, I4 b) { return {_mm_add_epi32(a.v, b.v)}; }
  friend I4 operator&(I4 a, I4 b) { return {_mm_and_si128(a.v, b.v)}; }
  friend I4 operator^(I4 a, I4 b) { return {_mm_xor_si128(a.v, b.v)}; }
  template <int N>
  I4 shr() const { return {_mm_srli_epi32(v, N)}; }  // logical, as on std::uint32_t
  // Low 32 bits of the product (SSE2 has no pmulld): what uint32 * uint32 gives.
  friend I4 operator*(I4 a, I4 b) {
    const __m128i even = _mm_mul_epu32(a.v, b.v);
    const __m128i odd = _mm_mul_epu32(_mm_srli_si128(a.v, 4), _mm_srli_si128(b.v, 4));
    return {_mm_unpacklo_epi32(_mm_shuffle_epi32(even, _MM_SHUFFLE(0, 0, 2, 0)),
                               _mm_shuffle_epi32(odd, _MM_SHUFFLE(0, 0, 2, 0)))};
  }
  void store(std::int32_t* p) const { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); }
};

struct F4 {
  __m128 v;
  static F4 splat(float x) { return {_mm_set1_ps(x)}; }
  static F4 load(const float* p) { return {_mm_loadu_ps(p)}; }
  static F4 set(float a, float b, float c, float d) { return {_mm_setr_ps(a, b, c, d)}; }
  void store(float* p) const { _mm_storeu_ps(p, v); }
  friend F4 operator+(F4 a, F4 b) { return {_mm_add_ps(a.v, b.v)}; }
  friend F4 operator-(F4 a, F4 b) { return {_mm_sub_ps(a.v, b.v)}; }
  friend F4 operator*(F4 a, F4 b) { return {_mm_mul_ps(a.v, b.v)}; }
  friend F4 operator/(F4 a, F4 b) { return {_mm_div_ps(a.v, b.v)}; }
  friend F4 operator+(F4 a, float b) { return a + splat(b); }
  friend F4 operator+(float a, F4 b) { return splat(a) + b; }
  friend F4 operator-(F4 a, float b) { return a - splat(b); }
  friend F4 operator-(float a, F4 b) { return splat(a) - b; }
  friend F4 operator*(F4 a, float b) { return a * splat(b); }
  friend F4 operator*(float a, F4 b) { return splat(a) * b; }
  friend F4 operator/(F4 a, float b) { return a / splat(b); }
};
struct M4 {  // a lane mask from a comparison
  __m128 v;
  bool none() const { return _mm_movemask_ps(v) == 0; }
};
inline M4 operator<(F4 a, F4 b) { return {_mm_cmplt_ps(a.v, b.v)}; }
inline M4 operator||(M4 a, M4 b) { return {_mm_or_ps(a.v, b.v)}; }
inline M4 operator!(M4 a) { return {_mm_xor_ps(a.v, _mm_castsi128_ps(_mm_set1_epi32(-1)))}; }
inline I4 truncate4(F4 x) { return {_mm_cvttps_epi32(x.v)}; }  // static_cast<int>
inline M4 operator>(F4 a, float b) { return {_mm_cmpgt_ps(a.v, _mm_set1_ps(b))}; }
inline F4 select(M4 m, F4 a, F4 b) { return {_mm_or_ps(_mm_and_ps(m.v, a.v), _mm_andnot_ps(m.v, b.v))}; }
// std::min(a, b) is (b < a) ? b : a, std::max(a, b) is (a < b) ? b : a: the same
// value as minps / maxps for numbers (no NaN reaches the floor shading).
inline F4 vmin(F4 a, F4 b) { return {_mm_min_ps(a.v, b.v)}; }
inline F4 vmax(F4 a, F4 b) { return {_mm_max_ps(a.v, b.v)}; }
inline F4 vsqrt(F4 a) { return {_mm_sqrt_ps(a.v)}; }
inline F4 toFloat(I4 a) { return {_mm_cvtepi32_ps(a.v)}; }
// ifloor() of render_internal.hpp: truncate, minus one where that rounded up.
inline I4 ifloor4(F4 x) {
  const __m128i i = _mm_cvttps_epi32(x.v);
  const __m128 up = _mm_cmplt_ps(x.v, _mm_cvtepi32_ps(i));
  return {_mm_add_epi32(i, _mm_castps_si128(up))};  // a true mask is -1
}
#else
struct I4 {
  std::int32_t v[4];
  static I4 splat(std::int32_t x) { return {{x, x, x, x}}; }
#define SL_I4_OP(op, expr)                                                   \
  friend I4 operator op(I4 a, I4 b) {                                        \
    I4 r;                                                                    \
    for (int k = 0; k < 4; ++k) {                                            \
      const auto x = static_cast<std::uint32_t>(a.v[k]), y = static_cast<std::uint32_t>(b.v[k]); \
      r.v[k] = static_cast<std::int32_t>(expr);                              \
    }                                                                        \
    return r;                                                                \
  }
  SL_I4_OP(+, x + y)
  SL_I4_OP(&, x & y)
  SL_I4_OP(^, x ^ y)
  SL_I4_OP(*, x * y)
#undef SL_I4_OP
  template <int N>
  I4 shr() const {
    I4 r;
    for (int k = 0; k < 4; ++k) r.v[k] = static_cast<std::int32_t>(static_cast<std::uint32_t>(v[k]) >> N);
    return r;
  }
  void store(std::int32_t* p) const { std::copy(v, v + 4, p); }
};
struct F4 {
  float v[4];
  static F4 splat(float x) { return {{x, x, x, x}}; }
  static F4 load(const float* p) { return {{p[0], p[1], p[2], p[3]}}; }
  static F4 set(float a, float b, float c, float d) { return {{a, b, c, d}}; }
  void store(float* p) const { std::copy(v, v + 4, p); }
#define SL_F4_OP(op)                                                                  \
  friend F4 operator op(F4 a, F4 b) { return {{a.v[0] op b.v[0], a.v[1] op b.v[1], a.v[2] op b.v[2], a.v[3] op b.v[3]}}; } \
  friend F4 operator op(F4 a, float b) { return a op splat(b); }                      \
  friend F4 operator op(float a, F4 b) { return splat(a) op b; }
  SL_F4_OP(+)
  SL_F4_OP(-)
  SL_F4_OP(*)
  SL_F4_OP(/)
#undef SL_F4_OP
};
struct M4 {
  bool v[4];
  bool none() const { return !v[0] && !v[1] && !v[2] && !v[3]; }
};
inline M4 operator<(F4 a, F4 b) { return {{a.v[0] < b.v[0], a.v[1] < b.v[1], a.v[2] < b.v[2], a.v[3] < b.v[3]}}; }
inline M4 operator||(M4 a, M4 b) { return {{a.v[0] || b.v[0], a.v[1] || b.v[1], a.v[2] || b.v[2], a.v[3] || b.v[3]}}; }
inline M4 operator!(M4 a) { return {{!a.v[0], !a.v[1], !a.v[2], !a.v[3]}}; }
inline I4 truncate4(F4 x) {
  return {{static_cast<std::int32_t>(x.v[0]), static_cast<std::int32_t>(x.v[1]), static_cast<std::int32_t>(x.v[2]),
           static_cast<std::int32_t>(x.v[3])}};
}
inline M4 operator>(F4 a, float b) { return {{a.v[0] > b, a.v[1] > b, a.v[2] > b, a.v[3] > b}}; }
inline F4 select(M4 m, F4 a, F4 b) {
  return {{m.v[0] ? a.v[0] : b.v[0], m.v[1] ? a.v[1] : b.v[1], m.v[2] ? a.v[2] : b.v[2], m.v[3] ? a.v[3] : b.v[3]}};
}
inline F4 vmin(F4 a, F4 b) { return {{std::min(a.v[0], b.v[0]), std::min(a.v[1], b.v[1]), std::min(a.v[2], b.v[2]), std::min(a.v[3], b.v[3])}}; }
inline F4 vmax(F4 a, F4 b) { return {{std::max(a.v[0], b.v[0]), std::max(a.v[1], b.v[1]), std::max(a.v[2], b.v[2]), std::max(a.v[3], b.v[3])}}; }
inline F4 vsqrt(F4 a) { return {{std::sqrt(a.v[0]), std::sqrt(a.v[1]), std::sqrt(a.v[2]), std::sqrt(a.v[3])}}; }
inline F4 toFloat(I4 a) {
  return {{static_cast<float>(a.v[0]), static_cast<float>(a.v[1]), static_cast<float>(a.v[2]), static_cast<float>(a.v[3])}};
}
inline I4 ifloor4(F4 x) {
  I4 r;
  for (int k = 0; k < 4; ++k) {
    const auto i = static_cast<std::int32_t>(x.v[k]);
    r.v[k] = i - (x.v[k] < static_cast<float>(i) ? 1 : 0);
  }
  return r;
}
#endif

inline F4 vclamp(F4 x, float lo, float hi) { return vmin(vmax(x, F4::splat(lo)), F4::splat(hi)); }
inline F4 vmin(F4 a, float b) { return vmin(a, F4::splat(b)); }
inline F4 vmax(F4 a, float b) { return vmax(a, F4::splat(b)); }

}  // namespace sightline::sim::render
