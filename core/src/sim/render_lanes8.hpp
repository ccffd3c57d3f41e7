#pragma once
// Eight floats at once (AVX2) for the renderer's floor: render_lanes.hpp's F4,
// I4, M4 on 256-bit registers, the same IEEE single-precision operation per
// lane (no FMA). Included only by render_avx2.cpp, inside its
// `#pragma GCC target("avx2")` region: nothing here may be compiled for the
// default target.
#include <immintrin.h>

#include <cstdint>

namespace sightline::sim::render {

#define SL_AVX2_INLINE inline __attribute__((always_inline))

struct I8 {
  __m256i v;
  static SL_AVX2_INLINE I8 splat(std::int32_t x) { return {_mm256_set1_epi32(x)}; }
  friend SL_AVX2_INLINE I8 operator+(I8 a, I8 b) { return {_mm256_add_epi32(a.v, b.v)}; }
  friend SL_AVX2_INLINE I8 operator&(I8 a, I8 b) { return {_mm256_and_si256(a.v, b.v)}; }
  friend SL_AVX2_INLINE I8 operator^(I8 a, I8 b) { return {_mm256_xor_si256(a.v, b.v)}; }
  // Low 32 bits of the product: what uint32 * uint32 gives.
  friend SL_AVX2_INLINE I8 operator*(I8 a, I8 b) { return {_mm256_mullo_epi32(a.v, b.v)}; }
  template <int N>
  SL_AVX2_INLINE I8 shr() const { return {_mm256_srli_epi32(v, N)}; }  // logical, as on std::uint32_t
};

struct F8 {
  __m256 v;
  static SL_AVX2_INLINE F8 splat(float x) { return {_mm256_set1_ps(x)}; }
  static SL_AVX2_INLINE F8 load(const float* p) { return {_mm256_loadu_ps(p)}; }
  SL_AVX2_INLINE void store(float* p) const { _mm256_storeu_ps(p, v); }
  friend SL_AVX2_INLINE F8 operator+(F8 a, F8 b) { return {_mm256_add_ps(a.v, b.v)}; }
  friend SL_AVX2_INLINE F8 operator-(F8 a, F8 b) { return {_mm256_sub_ps(a.v, b.v)}; }
  friend SL_AVX2_INLINE F8 operator*(F8 a, F8 b) { return {_mm256_mul_ps(a.v, b.v)}; }
  friend SL_AVX2_INLINE F8 operator/(F8 a, F8 b) { return {_mm256_div_ps(a.v, b.v)}; }
  friend SL_AVX2_INLINE F8 operator+(F8 a, float b) { return a + splat(b); }
  friend SL_AVX2_INLINE F8 operator+(float a, F8 b) { return splat(a) + b; }
  friend SL_AVX2_INLINE F8 operator-(F8 a, float b) { return a - splat(b); }
  friend SL_AVX2_INLINE F8 operator-(float a, F8 b) { return splat(a) - b; }
  friend SL_AVX2_INLINE F8 operator*(F8 a, float b) { return a * splat(b); }
  friend SL_AVX2_INLINE F8 operator*(float a, F8 b) { return splat(a) * b; }
  friend SL_AVX2_INLINE F8 operator/(F8 a, float b) { return a / splat(b); }
};
struct M8 {  // a lane mask from a comparison
  __m256 v;
  SL_AVX2_INLINE bool none() const { return _mm256_movemask_ps(v) == 0; }
};
// The SSE comparisons' predicates (cmpltps: LT_OS; cmpgtps: GT_OS).
SL_AVX2_INLINE M8 operator<(F8 a, F8 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_LT_OS)}; }
SL_AVX2_INLINE M8 operator>(F8 a, float b) { return {_mm256_cmp_ps(a.v, _mm256_set1_ps(b), _CMP_GT_OS)}; }
SL_AVX2_INLINE M8 operator||(M8 a, M8 b) { return {_mm256_or_ps(a.v, b.v)}; }
SL_AVX2_INLINE M8 operator!(M8 a) { return {_mm256_xor_ps(a.v, _mm256_castsi256_ps(_mm256_set1_epi32(-1)))}; }
SL_AVX2_INLINE I8 truncate8(F8 x) { return {_mm256_cvttps_epi32(x.v)}; }  // static_cast<int>
SL_AVX2_INLINE F8 select(M8 m, F8 a, F8 b) { return {_mm256_or_ps(_mm256_and_ps(m.v, a.v), _mm256_andnot_ps(m.v, b.v))}; }
// minps / maxps: std::min / std::max for numbers (render_lanes.hpp).
SL_AVX2_INLINE F8 vmin(F8 a, F8 b) { return {_mm256_min_ps(a.v, b.v)}; }
SL_AVX2_INLINE F8 vmax(F8 a, F8 b) { return {_mm256_max_ps(a.v, b.v)}; }
SL_AVX2_INLINE F8 vmin(F8 a, float b) { return vmin(a, F8::splat(b)); }
SL_AVX2_INLINE F8 vmax(F8 a, float b) { return vmax(a, F8::splat(b)); }
SL_AVX2_INLINE F8 vclamp(F8 x, float lo, float hi) { return vmin(vmax(x, F8::splat(lo)), F8::splat(hi)); }
SL_AVX2_INLINE F8 vsqrt(F8 a) { return {_mm256_sqrt_ps(a.v)}; }
SL_AVX2_INLINE F8 toFloat(I8 a) { return {_mm256_cvtepi32_ps(a.v)}; }
// ifloor() of render_internal.hpp: truncate, minus one where that rounded up.
SL_AVX2_INLINE I8 ifloor8(F8 x) {
  const __m256i i = _mm256_cvttps_epi32(x.v);
  const __m256 up = _mm256_cmp_ps(x.v, _mm256_cvtepi32_ps(i), _CMP_LT_OS);
  return {_mm256_add_epi32(i, _mm256_castps_si256(up))};  // a true mask is -1
}

}  // namespace sightline::sim::render
