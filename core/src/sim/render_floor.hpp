#pragma once
// (Headers of the renderer include each other by file name, so that tests can
// include them by path.)
// The renderer's floor shading: the light map lookup and the textures, per pixel
// (the reference) and for four pixels at once (the same formulas on F4 lanes,
// bit-identical lane by lane; render_lanes.hpp). Included by renderer.cpp only.
#include "render_internal.hpp"
#include "render_lanes.hpp"

#include <cstring>

#if defined(__GNUC__)
#define SL_HOT_INLINE inline __attribute__((always_inline))
#else
#define SL_HOT_INLINE inline
#endif

namespace sightline::sim {

using namespace render;

SL_HOT_INLINE float Renderer::Impl::floorLight(float x, float y) const {
  if (!lightData) return lightDefault;
  const float gx = (x - flx0) * invCell, gy = (y - fly0) * invCell;
  if (!(gx >= 0 && gy >= 0 && gx < lightMaxGx && gy < lightMaxGy)) return lightDefault;
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const float tx = gx - i, ty = gy - j;
  const float* r0 = lightData + static_cast<std::size_t>(j) * lightStride + i;
  const float* r1 = r0 + lightStride;
  const float top = r0[0] + (r0[1] - r0[0]) * tx, bot = r1[0] + (r1[1] - r1[0]) * tx;
  return top + (bot - top) * ty;
}

// The texture kind is a template parameter so that the per-pixel loop carries
// no switch (render() picks the instance once per frame).
template <FloorTexture T>
SL_HOT_INLINE cv::Vec3f Renderer::Impl::floorTexture(float x, float y, float w) const {
  const Floor& f = world.floor;
  const float sc = static_cast<float>(f.scale_m), isc = invScale;
  switch (T) {
    case FloorTexture::Plain: {
      // Faint large-scale mottling so that a plain floor is not perfectly uniform.
      const float m = valueNoise(x * 2.0f, y * 2.0f, 11) - 0.5f;
      return f.colour * (1.0f + 0.06f * m);
    }
    case FloorTexture::Tiles: {
      const float u = x * isc, v = y * isc, wu = w * isc;
      const float g = 0.035f;
      const float gx = filteredPulse(u + 0.5f * g, g, wu), gy = filteredPulse(v + 0.5f * g, g, wu);
      const float grout = 1 - (1 - gx) * (1 - gy);
      const float var = 1.0f + 0.08f * (hash01(ifloor(u),
                                                ifloor(v), 7) - 0.5f);
      const float fs = fade(w, 1.f / 120.f);
      const float speck = fs > 0 ? 0.08f * (valueNoise(x * 120.f, y * 120.f, 3) - 0.5f) * fs : 0.f;
      return mix(f.colour * (var + speck), f.colour2, grout);
    }
    case FloorTexture::Checker: {
      const float u = x * isc, v = y * isc, wu = w * isc;
      const float a = filteredPulse(u, 0.5f, wu), b = filteredPulse(v, 0.5f, wu);
      return mix(f.colour, f.colour2, a * (1 - b) + (1 - a) * b);
    }
    case FloorTexture::Carpet:
    case FloorTexture::Pattern: {
      const float csc = T == FloorTexture::Carpet ? sc : 0.06f;
      const float icsc = T == FloorTexture::Carpet ? isc : 1.0f / 0.06f;
      // Octaves that the pixel footprint averages away are skipped.
      float n = 0;
      if (const float f1 = fade(w, csc); f1 > 0) n += 0.45f * (valueNoise(x * icsc, y * icsc, 1) - 0.5f) * f1;
      if (const float f2 = fade(w, csc * 0.25f); f2 > 0)
        n += 0.30f * (valueNoise(x * 4 * icsc, y * 4 * icsc, 2) - 0.5f) * f2;
      if (const float f3 = fade(w, 1.f / 600.f); f3 > 0) n += 0.55f * (valueNoise(x * 600.f, y * 600.f, 5) - 0.5f) * f3;
      if (T == FloorTexture::Carpet) return mix(f.colour, f.colour2, std::clamp(0.5f + 1.6f * n, 0.f, 1.f));
      const cv::Vec3f base = f.colour * (1.0f + 0.5f * n);
      // Diamond lattice lines and a dot in each diamond.
      const float a = (x + y) * isc, b = (x - y) * isc, wu = w * isc;
      const float g = 0.06f;
      const float la = filteredPulse(a + 0.5f * g, g, wu), lb = filteredPulse(b + 0.5f * g, g, wu);
      const float fa = a - ffloor(a) - 0.5f, fb = b - ffloor(b) - 0.5f;
      const float r = std::sqrt(fa * fa + fb * fb);
      const float dot = std::clamp((0.14f - r) / std::max(wu, 0.01f) + 0.5f, 0.f, 1.f);
      const float dotFaded = dot + (0.06f - dot) * std::clamp(wu * 3.f - 0.3f, 0.f, 1.f);
      const float motif = std::clamp(1 - (1 - la) * (1 - lb) + dotFaded, 0.f, 1.f);
      return mix(base, f.colour2 * (1.0f + 0.3f * n), motif);
    }
  }
  return f.colour;
}


namespace render {

// ---- four pixels at once: the formulas above, operation for operation ----

SL_HOT_INLINE F4 valueNoise4(F4 x, F4 y, std::uint32_t seed) {
  const I4 jx = ifloor4(x), jy = ifloor4(y);
  const F4 fx = toFloat(jx), fy = toFloat(jy);
  const I4 ix = jx + I4::splat(static_cast<std::int32_t>(seed * 131u));
  const I4 iy = jy + I4::splat(static_cast<std::int32_t>(seed * 71u));
  F4 tx = x - fx, ty = y - fy;
  tx = tx * tx * (3.0f - 2.0f * tx);
  ty = ty * ty * (3.0f - 2.0f * ty);
  const I4 mask = I4::splat(kLattice - 1);
  alignas(16) std::int32_t c0[4], c1[4], r0[4], r1[4];
  (ix & mask).store(c0);
  ((ix + I4::splat(1)) & mask).store(c1);
  (iy & mask).store(r0);
  ((iy + I4::splat(1)) & mask).store(r1);
  const std::uint8_t* lat = kLat;
  float a[4], b[4], c[4], d[4];
  for (int k = 0; k < 4; ++k) {
    const std::uint8_t* row0 = lat + r0[k] * kLattice;
    const std::uint8_t* row1 = lat + r1[k] * kLattice;
    a[k] = row0[c0[k]], b[k] = row0[c1[k]], c[k] = row1[c0[k]], d[k] = row1[c1[k]];
  }
  const F4 A = F4::load(a), B = F4::load(b), C = F4::load(c), D = F4::load(d);
  const F4 top = A + (B - A) * tx, bot = C + (D - C) * tx;
  return (top + (bot - top) * ty) * (1.0f / 255.0f);
}

// The light map for four floor points: floorLight() lane by lane.
SL_HOT_INLINE F4 floorLight4(const Renderer::Impl& m, F4 x, F4 y) {
  if (!m.lightData) return F4::splat(m.lightDefault);
  const F4 gx = (x - m.flx0) * m.invCell, gy = (y - m.fly0) * m.invCell;
  // !(gx >= 0 && gy >= 0 && gx < max && gy < max), written with < only.
  const M4 out = gx < F4::splat(0.0f) || gy < F4::splat(0.0f) || !(gx < F4::splat(m.lightMaxGx)) ||
                 !(gy < F4::splat(m.lightMaxGy));
  const F4 gxi = select(out, F4::splat(0.0f), gx), gyi = select(out, F4::splat(0.0f), gy);
  const I4 i = truncate4(gxi), j = truncate4(gyi);
  const F4 tx = gxi - toFloat(i), ty = gyi - toFloat(j);
  alignas(16) std::int32_t ii[4], jj[4];
  i.store(ii), j.store(jj);
  float a[4], b[4], c[4], d[4];
  for (int k = 0; k < 4; ++k) {
    const float* r0 = m.lightData + static_cast<std::size_t>(jj[k]) * m.lightStride + ii[k];
    const float* r1 = r0 + m.lightStride;
    a[k] = r0[0], b[k] = r0[1], c[k] = r1[0], d[k] = r1[1];
  }
  const F4 A = F4::load(a), B = F4::load(b), C = F4::load(c), D = F4::load(d);
  const F4 top = A + (B - A) * tx, bot = C + (D - C) * tx;
  return select(out, F4::splat(m.lightDefault), top + (bot - top) * ty);
}

// Bytes of n interleaved channel values from their noise-free values (colour x
// vignetting x 255) and noise samples: what the tile loop computes per channel.
inline void exposeRow(const float* rad, const std::int8_t* nz, float noiseScale, int n, std::uint8_t* out) {
  int k = 0;
#if SL_LANES_SSE2
  const __m128 ns = _mm_set1_ps(noiseScale), half = _mm_set1_ps(0.5f), zero = _mm_setzero_ps(),
               top = _mm_set1_ps(255.f);
  for (; k + 4 <= n; k += 4) {
    std::int32_t raw;
    std::memcpy(&raw, nz + k, 4);
    const __m128i b = _mm_cvtsi32_si128(raw);
    const __m128i w = _mm_srai_epi16(_mm_unpacklo_epi8(b, b), 8);
    const __m128 nn = _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpacklo_epi16(w, w), 16));
    const __m128 x = _mm_add_ps(_mm_add_ps(_mm_loadu_ps(rad + k), _mm_mul_ps(nn, ns)), half);
    const __m128i q = _mm_cvttps_epi32(_mm_min_ps(_mm_max_ps(x, zero), top));
    const __m128i bytes = _mm_packus_epi16(_mm_packs_epi32(q, q), _mm_packs_epi32(q, q));
    const std::int32_t o = _mm_cvtsi128_si32(bytes);
    std::memcpy(out + k, &o, 4);
  }
#endif
  for (; k < n; ++k) out[k] = static_cast<std::uint8_t>(std::clamp(rad[k] + nz[k] * noiseScale + 0.5f, 0.f, 255.f));
}

// Four pixels' output bytes from their colours (interleaved, col[0..11]), the
// vignetting and the sensor noise (nz: 12 interleaved samples), exactly as
// the per-pixel loop computes them: clamp(c * vig * 255 + nz * scale + 0.5) truncated.
SL_HOT_INLINE void storePixels4(const float* col, const float* vig, const std::int8_t* nz, float noiseScale,
                                cv::Vec3b* px) {
#if SL_LANES_SSE2
  const __m128 vg = _mm_mul_ps(_mm_loadu_ps(vig), _mm_set1_ps(255.f));
  // Per channel value: vg of pixels 0 0 0 1 | 1 1 2 2 | 2 3 3 3.
  const __m128 v0 = _mm_shuffle_ps(vg, vg, _MM_SHUFFLE(1, 0, 0, 0));
  const __m128 v1 = _mm_shuffle_ps(vg, vg, _MM_SHUFFLE(2, 2, 1, 1));
  const __m128 v2 = _mm_shuffle_ps(vg, vg, _MM_SHUFFLE(3, 3, 3, 2));
  std::int64_t lo;
  std::int32_t hi;
  std::memcpy(&lo, nz, 8), std::memcpy(&hi, nz + 8, 4);
  const __m128i b8 = _mm_unpacklo_epi64(_mm_cvtsi64_si128(lo), _mm_cvtsi32_si128(hi));
  const __m128i w16lo = _mm_srai_epi16(_mm_unpacklo_epi8(b8, b8), 8), w16hi = _mm_srai_epi16(_mm_unpackhi_epi8(b8, b8), 8);
  const __m128 n0 = _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpacklo_epi16(w16lo, w16lo), 16));
  const __m128 n1 = _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpackhi_epi16(w16lo, w16lo), 16));
  const __m128 n2 = _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpacklo_epi16(w16hi, w16hi), 16));
  const float* c = col;
  const __m128 ns = _mm_set1_ps(noiseScale), half = _mm_set1_ps(0.5f), zero = _mm_setzero_ps(),
               top = _mm_set1_ps(255.f);
  auto channel = [&](__m128 cc, __m128 vv, __m128 nn) {
    const __m128 x = _mm_add_ps(_mm_add_ps(_mm_mul_ps(cc, vv), _mm_mul_ps(nn, ns)), half);
    return _mm_cvttps_epi32(_mm_min_ps(_mm_max_ps(x, zero), top));
  };
  const __m128i p0 = channel(_mm_loadu_ps(c), v0, n0), p1 = channel(_mm_loadu_ps(c + 4), v1, n1),
                p2 = channel(_mm_loadu_ps(c + 8), v2, n2);
  const __m128i bytes = _mm_packus_epi16(_mm_packs_epi32(p0, p1), _mm_packs_epi32(p2, p2));
  auto* out = reinterpret_cast<std::uint8_t*>(px);
  const std::int64_t b0 = _mm_cvtsi128_si64(bytes);
  const std::int32_t b1 = _mm_cvtsi128_si32(_mm_srli_si128(bytes, 8));
  std::memcpy(out, &b0, 8), std::memcpy(out + 8, &b1, 4);
#else
  for (int k = 0; k < 4; ++k) {
    const float vg = vig[k] * 255.f;
    for (int ch = 0; ch < 3; ++ch)
      px[k][ch] = static_cast<std::uint8_t>(std::clamp(col[3 * k + ch] * vg + nz[3 * k + ch] * noiseScale + 0.5f, 0.f, 255.f));
  }
#endif
}

// The texture formulas on four lanes (render_lanes_body.hpp; render_avx2.cpp
// includes the same body for eight).
namespace lanes4 {
using V = F4;
using VI = I4;
using VM = M4;
SL_HOT_INLINE VI ifloorV(V x) { return ifloor4(x); }
SL_HOT_INLINE V valueNoiseV(V x, V y, std::uint32_t seed) { return valueNoise4(x, y, seed); }
#include "render_lanes_body.hpp"
}  // namespace lanes4

}  // namespace render
}  // namespace sightline::sim
