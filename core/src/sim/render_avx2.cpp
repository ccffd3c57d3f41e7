// The renderer's floor eight pixels at a time (AVX2, chosen at run time;
// render_avx2.hpp). The texture formulas are render_lanes_body.hpp's, the
// same as the four-pixel path's; the gathers (noise lattice, light map) are the
// hardware's. Everything after the target pragma is compiled for AVX2 and is
// reached only where the CPU has it; the headers before it are compiled for the
// default target, as everywhere else, so that no inline function shared with
// other files is built with AVX2 here.
#include "sim/render_avx2.hpp"

#include <atomic>
#include <cstddef>

#include "sim/render_floor.hpp"

#if defined(__GNUC__) && defined(__x86_64__)
#define SL_RENDER_AVX2 1
#endif

namespace sightline::sim::render {

namespace {
std::atomic<bool> avx2Allowed{true};  // allowRendererAvx2 (tests)
}

void allowRendererAvx2(bool on) { avx2Allowed.store(on, std::memory_order_relaxed); }

#if SL_RENDER_AVX2
bool rendererAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2 && avx2Allowed.load(std::memory_order_relaxed);
}
#else
bool rendererAvx2() { return false; }
void floorRowAvx2(const Renderer::Impl&, const FloorScalars&, const int*, const int*, int, float*) {}
int storeRowAvx2(const float*, const float*, const std::int8_t*, float, int, cv::Vec3b*) { return 0; }
void traceAvx2(const Renderer::Impl&, std::size_t, const std::uint16_t*, std::size_t, const LocalPrim*, const float*, Hit*) {}
void objectsAvx2(const Renderer::Impl&, const ObjectScalars&, const LocalPrim*, const Hit*, const int*, const int*, int,
                 float*) {}
bool floorColoursAvx2(const Renderer::Impl&, const float*, const float*, const float*, int, float*, float*, float*) {
  return false;
}
#endif

}  // namespace sightline::sim::render

#if SL_RENDER_AVX2
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif

#include "sim/render_lanes8.hpp"

namespace sightline::sim::render {
namespace lanes8 {

using V = F8;
using VI = I8;
using VM = M8;
SL_AVX2_INLINE VI ifloorV(V x) { return ifloor8(x); }

SL_AVX2_INLINE __m256i bytesAt(const std::uint8_t* base, __m256i off) {
  return _mm256_i32gather_epi32(reinterpret_cast<const int*>(base), off, 1);  // the lattice has 3 bytes of padding
}

// valueNoise() per lane; a lattice corner pair (x, x + 1) is one 32-bit gather
// except where x + 1 wraps round the lattice.
SL_AVX2_INLINE V valueNoiseV(V x, V y, std::uint32_t seed) {
  const VI jx = ifloor8(x), jy = ifloor8(y);
  const V fx = toFloat(jx), fy = toFloat(jy);
  const VI ix = jx + VI::splat(static_cast<std::int32_t>(seed * 131u));
  const VI iy = jy + VI::splat(static_cast<std::int32_t>(seed * 71u));
  V tx = x - fx, ty = y - fy;
  tx = tx * tx * (3.0f - 2.0f * tx);
  ty = ty * ty * (3.0f - 2.0f * ty);
  const __m256i mask = _mm256_set1_epi32(kLattice - 1), low = _mm256_set1_epi32(0xff);
  const __m256i c0 = _mm256_and_si256(ix.v, mask);
  const __m256i r0 = _mm256_slli_epi32(_mm256_and_si256(iy.v, mask), 9);
  const __m256i r1 = _mm256_slli_epi32(_mm256_and_si256(_mm256_add_epi32(iy.v, _mm256_set1_epi32(1)), mask), 9);
  static_assert(kLattice == 512, "rows are 1 << 9 bytes");
  const __m256i g0 = bytesAt(kLat, _mm256_add_epi32(r0, c0)), g1 = bytesAt(kLat, _mm256_add_epi32(r1, c0));
  __m256i a = _mm256_and_si256(g0, low), b = _mm256_and_si256(_mm256_srli_epi32(g0, 8), low);
  __m256i c = _mm256_and_si256(g1, low), d = _mm256_and_si256(_mm256_srli_epi32(g1, 8), low);
  const __m256i wrap = _mm256_cmpeq_epi32(c0, mask);
  if (!_mm256_testz_si256(wrap, wrap)) {  // x + 1 is column 0
    b = _mm256_blendv_epi8(b, _mm256_and_si256(bytesAt(kLat, r0), low), wrap);
    d = _mm256_blendv_epi8(d, _mm256_and_si256(bytesAt(kLat, r1), low), wrap);
  }
  const V A{_mm256_cvtepi32_ps(a)}, B{_mm256_cvtepi32_ps(b)}, C{_mm256_cvtepi32_ps(c)}, D{_mm256_cvtepi32_ps(d)};
  const V top = A + (B - A) * tx, bot = C + (D - C) * tx;
  return (top + (bot - top) * ty) * (1.0f / 255.0f);
}

#include "sim/render_lanes_body.hpp"

// floorLight() per lane (floorLight4's formulas).
SL_AVX2_INLINE V floorLight8(const Renderer::Impl& m, V x, V y) {
  if (!m.lightData) return V::splat(m.lightDefault);
  const V gx = (x - m.flx0) * m.invCell, gy = (y - m.fly0) * m.invCell;
  const VM out = gx < V::splat(0.0f) || gy < V::splat(0.0f) || !(gx < V::splat(m.lightMaxGx)) ||
                 !(gy < V::splat(m.lightMaxGy));
  const V gxi = select(out, V::splat(0.0f), gx), gyi = select(out, V::splat(0.0f), gy);
  const I8 i = truncate8(gxi), j = truncate8(gyi);
  const V tx = gxi - toFloat(i), ty = gyi - toFloat(j);
  const auto stride = static_cast<std::int32_t>(m.lightStride);
  const __m256i at = _mm256_add_epi32(_mm256_mullo_epi32(j.v, _mm256_set1_epi32(stride)), i.v);
  const float* p = m.lightData;
  const V A{_mm256_i32gather_ps(p, at, 4)}, B{_mm256_i32gather_ps(p + 1, at, 4)};
  const V C{_mm256_i32gather_ps(p + stride, at, 4)}, D{_mm256_i32gather_ps(p + stride + 1, at, 4)};
  const V top = A + (B - A) * tx, bot = C + (D - C) * tx;
  return select(out, V::splat(m.lightDefault), top + (bot - top) * ty);
}

// Colour of eight floor points (light included), as PixelShader::shade().
template <FloorTexture T>
SL_AVX2_INLINE CV shade8(const Renderer::Impl& m, const FloorScalars& f, V lx, V ly, V w) {
  const V wx = V::splat(f.fcamX) + V::splat(f.fct) * lx - V::splat(f.fst) * ly;
  const V wy = V::splat(f.fcamY) + V::splat(f.fst) * lx + V::splat(f.fct) * ly;
  V light = floorLight8(m, wx, wy);
  if (f.shadeBegin != f.shadeEnd) {  // moving obstacles' shadows: per lane
    alignas(32) float ax[8], ay[8], l[8];
    wx.store(ax), wy.store(ay), light.store(l);
    for (int k = 0; k < 8; ++k)
      for (const ShadePatch* p = f.shadeBegin; p != f.shadeEnd; ++p) l[k] *= p->at(ax[k], ay[k]);
    light = V::load(l);
  }
  return floorTextureV<T>(m.world.floor, m.invScale, wx, wy, w) * light;
}

// Three channels of eight pixels stored interleaved (r0 g0 b0 r1 ...): out[0..23].
SL_AVX2_INLINE void interleave3(__m256 r, __m256 g, __m256 b, float* out) {
  // out0 = r0 g0 b0 r1 g1 b1 r2 g2 | out1 = b2 r3 g3 b3 r4 g4 b4 r5 | out2 = g5 b5 r6 g6 b6 r7 g7 b7:
  // each channel's lanes moved to its places (others don't care), then blended.
  const __m256i at0 = _mm256_setr_epi32(0, 0, 0, 1, 1, 1, 2, 2);
  const __m256 r0 = _mm256_permutevar8x32_ps(r, at0), g0 = _mm256_permutevar8x32_ps(g, at0);
  const __m256 b0 = _mm256_permutevar8x32_ps(b, at0);
  const __m256 o0 = _mm256_blend_ps(_mm256_blend_ps(r0, g0, 0x92), b0, 0x24);
  const __m256 r1 = _mm256_permutevar8x32_ps(r, _mm256_setr_epi32(3, 3, 3, 3, 4, 4, 4, 5));
  const __m256 g1 = _mm256_permutevar8x32_ps(g, _mm256_setr_epi32(3, 3, 3, 3, 4, 4, 4, 4));
  const __m256 b1 = _mm256_permutevar8x32_ps(b, _mm256_setr_epi32(2, 2, 2, 3, 3, 3, 4, 4));
  const __m256 o1 = _mm256_blend_ps(_mm256_blend_ps(b1, r1, 0x92), g1, 0x24);
  const __m256 r2 = _mm256_permutevar8x32_ps(r, _mm256_setr_epi32(6, 6, 6, 6, 6, 7, 7, 7));
  const __m256 g2 = _mm256_permutevar8x32_ps(g, _mm256_setr_epi32(5, 5, 5, 6, 6, 6, 7, 7));
  const __m256 b2 = _mm256_permutevar8x32_ps(b, _mm256_setr_epi32(5, 5, 5, 5, 6, 6, 6, 7));
  const __m256 o2 = _mm256_blend_ps(_mm256_blend_ps(g2, b2, 0x92), r2, 0x24);
  _mm256_storeu_ps(out, o0), _mm256_storeu_ps(out + 8, o1), _mm256_storeu_ps(out + 16, o2);
}

template <FloorTexture T>
void floorRow(const Renderer::Impl& m, const FloorScalars& f, const int* idx, const int* slot, int n, float* col) {
  for (int k0 = 0; k0 < n; k0 += 8) {
    // Eight neighbours load at once; otherwise gather (the last chunk repeats its last pixel).
    const bool run = k0 + 7 < n && idx[k0 + 7] == idx[k0] + 7 && slot[k0 + 7] == slot[k0] + 7;
    V lx, ly, w;
    if (run) {
      lx = V::load(&m.fpx[idx[k0]]), ly = V::load(&m.fpy[idx[k0]]), w = V::load(&m.fw[idx[k0]]);
    } else {
      alignas(32) int ii[8];
      for (int k = 0; k < 8; ++k) ii[k] = idx[std::min(k0 + k, n - 1)];
      const __m256i at = _mm256_load_si256(reinterpret_cast<const __m256i*>(ii));
      lx = {_mm256_i32gather_ps(m.fpx.data(), at, 4)}, ly = {_mm256_i32gather_ps(m.fpy.data(), at, 4)};
      w = {_mm256_i32gather_ps(m.fw.data(), at, 4)};
    }
    const CV c = shade8<T>(m, f, lx, ly, w);
    if (run) {  // interleaved in registers: whole-vector stores, which storeRowAvx2's loads read back at once
      interleave3(c.c[0].v, c.c[1].v, c.c[2].v, col + 3 * slot[k0]);
      continue;
    }
    alignas(32) float c0[8], c1[8], c2[8];
    c.c[0].store(c0), c.c[1].store(c1), c.c[2].store(c2);
    for (int k = 0; k < 8 && k0 + k < n; ++k) {
      float* out = col + 3 * slot[k0 + k];
      out[0] = c0[k], out[1] = c1[k], out[2] = c2[k];
    }
  }
}

// One value per channel of eight pixels: clamp(c * vg + nz * scale + 0.5) truncated.
SL_AVX2_INLINE __m256i channels8(__m256 c, __m256 vg, const std::int8_t* nz, __m256 ns) {
  const __m256 n = _mm256_cvtepi32_ps(_mm256_cvtepi8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(nz))));
  const __m256 x = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(c, vg), _mm256_mul_ps(n, ns)), _mm256_set1_ps(0.5f));
  return _mm256_cvttps_epi32(_mm256_min_ps(_mm256_max_ps(x, _mm256_setzero_ps()), _mm256_set1_ps(255.f)));
}

// Eight rays' Hits (trace()'s fields, lane by lane).
struct Hits8 {
  __m256 best;
  __m256i prim, face;
  __m256 nx, ny;
  static SL_AVX2_INLINE __m256i blendi(__m256i a, __m256i b, __m256 m) {
    return _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(a), _mm256_castsi256_ps(b), m));
  }
  SL_AVX2_INLINE void take(__m256 hit, __m256 t, int k, __m256i faceK) {
    best = _mm256_blendv_ps(best, t, hit);
    prim = blendi(prim, _mm256_set1_epi32(k), hit), face = blendi(face, faceK, hit);
  }
};

// nearer() on eight lanes: t < best, or a tie with a higher index.
SL_AVX2_INLINE __m256 nearer8(__m256 t, int k, const Hits8& h) {
  const __m256 tie = _mm256_and_ps(_mm256_cmp_ps(t, h.best, _CMP_EQ_OQ),
                                   _mm256_castsi256_ps(_mm256_cmpgt_epi32(h.prim, _mm256_set1_epi32(k))));
  return _mm256_or_ps(_mm256_cmp_ps(t, h.best, _CMP_LT_OS), tie);
}

// hitWall() on eight rays.
SL_AVX2_INLINE void wall8(const LocalPrim& l, int k, __m256 rx, __m256 ry, __m256 rs, __m256 live, Hits8& h) {
  const __m256 p0 = _mm256_set1_ps(l.p0), p1 = _mm256_set1_ps(l.p1), p2 = _mm256_set1_ps(l.p2), p3 = _mm256_set1_ps(l.p3);
  const __m256 den = _mm256_sub_ps(_mm256_mul_ps(rx, p3), _mm256_mul_ps(ry, p2));
  const __m256 absDen = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), den);
  const __m256 inv = _mm256_div_ps(_mm256_set1_ps(1.0f), den);
  const __m256 t = _mm256_mul_ps(_mm256_sub_ps(_mm256_mul_ps(p0, p3), _mm256_mul_ps(p1, p2)), inv);
  const __m256 f = _mm256_mul_ps(_mm256_sub_ps(_mm256_mul_ps(p0, ry), _mm256_mul_ps(p1, rx)), inv);
  const __m256 z = _mm256_mul_ps(rs, t);
  const __m256 nearer = nearer8(t, k, h);
  __m256 miss = _mm256_cmp_ps(absDen, _mm256_set1_ps(1e-9f), _CMP_LT_OS);
  miss = _mm256_or_ps(miss, _mm256_cmp_ps(f, _mm256_setzero_ps(), _CMP_LT_OS));
  miss = _mm256_or_ps(miss, _mm256_cmp_ps(f, _mm256_set1_ps(1.0f), _CMP_GT_OS));
  miss = _mm256_or_ps(miss, _mm256_cmp_ps(t, _mm256_set1_ps(1e-4f), _CMP_LE_OS));
  miss = _mm256_or_ps(miss, _mm256_cmp_ps(z, _mm256_set1_ps(l.z0), _CMP_LT_OS));
  miss = _mm256_or_ps(miss, _mm256_cmp_ps(z, _mm256_set1_ps(l.z1), _CMP_GT_OS));
  const __m256 hit = _mm256_andnot_ps(miss, _mm256_and_ps(nearer, live));
  if (_mm256_testz_ps(hit, hit)) return;
  h.take(hit, t, k, _mm256_setzero_si256());
  // The wall's normal facing the camera.
  const float len = std::sqrt(l.p2 * l.p2 + l.p3 * l.p3);
  const float nx = -l.p3 / len, ny = l.p2 / len;
  const __m256 dot = _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(nx), rx), _mm256_mul_ps(_mm256_set1_ps(ny), ry));
  const __m256 flip = _mm256_cmp_ps(dot, _mm256_setzero_ps(), _CMP_GT_OS);
  h.nx = _mm256_blendv_ps(h.nx, _mm256_blendv_ps(_mm256_set1_ps(nx), _mm256_set1_ps(-nx), flip), hit);
  h.ny = _mm256_blendv_ps(h.ny, _mm256_blendv_ps(_mm256_set1_ps(ny), _mm256_set1_ps(-ny), flip), hit);
}

// std::max / std::min exactly ((a < b) ? b : a and (b < a) ? b : a: which of
// two equal values, 0 and -0 included).
SL_AVX2_INLINE __m256 max8(__m256 a, __m256 b) { return _mm256_blendv_ps(a, b, _mm256_cmp_ps(a, b, _CMP_LT_OS)); }
SL_AVX2_INLINE __m256 min8(__m256 a, __m256 b) { return _mm256_blendv_ps(a, b, _mm256_cmp_ps(b, a, _CMP_LT_OS)); }

// hitPrism() on eight rays entering a prism's footprint over [tin, tout] where
// `live` (a miss elsewhere), (fnx, fny) the entry face's normal (boxes).
SL_AVX2_INLINE void prism8(const LocalPrim& l, int k, __m256 rx, __m256 ry, __m256 ris, __m256 tin, __m256 tout,
                           __m256 fnx, __m256 fny, __m256 live, Hits8& h) {
  __m256 hz0 = _mm256_mul_ps(_mm256_set1_ps(l.z0), ris), hz1 = _mm256_mul_ps(_mm256_set1_ps(l.z1), ris);
  const __m256 sw = _mm256_cmp_ps(hz0, hz1, _CMP_GT_OS);
  const __m256 lo = _mm256_blendv_ps(hz0, hz1, sw), hi = _mm256_blendv_ps(hz1, hz0, sw);
  hz0 = lo, hz1 = hi;
  const __m256 enter = max8(tin, hz0), exit = min8(tout, hz1);
  __m256 miss = _mm256_cmp_ps(enter, exit, _CMP_GT_OS);
  miss = _mm256_or_ps(miss, _mm256_cmp_ps(enter, _mm256_set1_ps(1e-4f), _CMP_LE_OS));
  const __m256 hit = _mm256_andnot_ps(miss, _mm256_and_ps(nearer8(enter, k, h), live));
  if (_mm256_testz_ps(hit, hit)) return;
  const __m256 top = _mm256_cmp_ps(hz0, tin, _CMP_GT_OS);  // entered through the top face
  h.take(hit, enter, k, Hits8::blendi(_mm256_setzero_si256(), _mm256_set1_epi32(1), top));
  if (l.kind == Prim::CylK) {
    const __m256 p5 = _mm256_set1_ps(l.p5);
    fnx = _mm256_div_ps(_mm256_sub_ps(_mm256_mul_ps(rx, enter), _mm256_set1_ps(l.p0)), p5);
    fny = _mm256_div_ps(_mm256_sub_ps(_mm256_mul_ps(ry, enter), _mm256_set1_ps(l.p1)), p5);
  }
  const __m256 side = _mm256_andnot_ps(top, hit);  // a top hit keeps the normal it had
  h.nx = _mm256_blendv_ps(h.nx, fnx, side), h.ny = _mm256_blendv_ps(h.ny, fny, side);
}

// One axis of boxInterval(): the slab [t0, t1] of the ray (origin o, direction
// d, half size h); `miss` where the ray runs parallel outside it.
SL_AVX2_INLINE void slab8(__m256 d, float o, float h, __m256& t0, __m256& t1, __m256& miss) {
  const __m256 absD = _mm256_andnot_ps(_mm256_set1_ps(-0.0f), d);
  const __m256 small = _mm256_cmp_ps(absD, _mm256_set1_ps(1e-9f), _CMP_LT_OS);
  if (std::abs(o) > h) miss = _mm256_or_ps(miss, small);
  const __m256 id = _mm256_div_ps(_mm256_set1_ps(1.0f), d);
  const __m256 a = _mm256_mul_ps(_mm256_set1_ps(-h - o), id), b = _mm256_mul_ps(_mm256_set1_ps(h - o), id);
  const __m256 sw = _mm256_cmp_ps(a, b, _CMP_GT_OS);
  t0 = _mm256_blendv_ps(_mm256_blendv_ps(a, b, sw), _mm256_set1_ps(-kInf), small);
  t1 = _mm256_blendv_ps(_mm256_blendv_ps(b, a, sw), _mm256_set1_ps(kInf), small);
}

// boxInterval() then hitPrism() on eight rays.
SL_AVX2_INLINE void box8(const LocalPrim& l, int k, __m256 rx, __m256 ry, __m256 ris, __m256 live, Hits8& h) {
  const __m256 p2 = _mm256_set1_ps(l.p2), p3 = _mm256_set1_ps(l.p3);
  const __m256 dx = _mm256_add_ps(_mm256_mul_ps(p2, rx), _mm256_mul_ps(p3, ry));
  const __m256 dy = _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(-l.p3), rx), _mm256_mul_ps(p2, ry));
  __m256 tx0, tx1, ty0, ty1, miss = _mm256_setzero_ps();
  slab8(dx, l.p0, l.p4, tx0, tx1, miss);
  slab8(dy, l.p1, l.p5, ty0, ty1, miss);
  const __m256 tin = max8(tx0, ty0), tout = min8(tx1, ty1);
  miss = _mm256_or_ps(miss, _mm256_cmp_ps(tin, tout, _CMP_GT_OS));
  live = _mm256_andnot_ps(miss, live);
  if (_mm256_testz_ps(live, live)) return;
  // The entry face's normal in the box frame (the x face where tx0 > ty0), rotated back.
  const __m256 xFace = _mm256_cmp_ps(tx0, ty0, _CMP_GT_OS), zero = _mm256_setzero_ps();
  const __m256 one = _mm256_set1_ps(1.f), minus = _mm256_set1_ps(-1.f);
  const __m256 sx = _mm256_blendv_ps(one, minus, _mm256_cmp_ps(dx, zero, _CMP_GT_OS));
  const __m256 sy = _mm256_blendv_ps(one, minus, _mm256_cmp_ps(dy, zero, _CMP_GT_OS));
  const __m256 bnx = _mm256_blendv_ps(zero, sx, xFace), bny = _mm256_blendv_ps(sy, zero, xFace);
  const __m256 fnx = _mm256_sub_ps(_mm256_mul_ps(p2, bnx), _mm256_mul_ps(p3, bny));
  const __m256 fny = _mm256_add_ps(_mm256_mul_ps(p3, bnx), _mm256_mul_ps(p2, bny));
  prism8(l, k, rx, ry, ris, tin, tout, fnx, fny, live, h);
}

// The cylinder's footprint interval then hitPrism() on eight rays.
SL_AVX2_INLINE void cyl8(const LocalPrim& l, int k, __m256 rx, __m256 ry, __m256 ris, __m256 live, Hits8& h) {
  const __m256 b = _mm256_add_ps(_mm256_mul_ps(rx, _mm256_set1_ps(l.p0)), _mm256_mul_ps(ry, _mm256_set1_ps(l.p1)));
  const __m256 disc = _mm256_sub_ps(_mm256_mul_ps(b, b), _mm256_set1_ps(l.p2));
  const __m256 miss = _mm256_cmp_ps(disc, _mm256_setzero_ps(), _CMP_LT_OS);
  const __m256 sq = _mm256_sqrt_ps(disc);
  const __m256 zero = _mm256_setzero_ps();
  prism8(l, k, rx, ry, ris, _mm256_sub_ps(b, sq), _mm256_add_ps(b, sq), zero, zero, _mm256_andnot_ps(miss, live), h);
}

Ray rayAt(const Renderer::Impl& m, std::size_t i) { return Ray{m.ux[i], m.uy[i], m.s[i], m.invS[i], &m.q[i]}; }

}  // namespace lanes8

void traceAvx2(const Renderer::Impl& m, std::size_t i0, const std::uint16_t* list, std::size_t n, const LocalPrim* lp,
               const float* nearH, Hit* hits) {
  const __m256 rx = _mm256_loadu_ps(&m.ux[i0]), ry = _mm256_loadu_ps(&m.uy[i0]), rs = _mm256_loadu_ps(&m.s[i0]);
  const __m256 ris = _mm256_loadu_ps(&m.invS[i0]);
  lanes8::Hits8 h{_mm256_loadu_ps(&m.hF[i0]), _mm256_set1_epi32(-1), _mm256_setzero_si256(), _mm256_setzero_ps(),
                  _mm256_setzero_ps()};
  __m256 done = _mm256_setzero_ps();
  alignas(32) float bs[8], nx[8], ny[8];
  alignas(32) std::int32_t pr[8], fc[8];
  auto spill = [&] {
    _mm256_store_ps(bs, h.best), _mm256_store_ps(nx, h.nx), _mm256_store_ps(ny, h.ny);
    _mm256_store_si256(reinterpret_cast<__m256i*>(pr), h.prim);
    _mm256_store_si256(reinterpret_cast<__m256i*>(fc), h.face);
  };
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint16_t k = list[j];
    // trace()'s end of the list, per lane: once beyond, a lane stays done.
    const __m256 reach = _mm256_add_ps(_mm256_mul_ps(h.best, _mm256_set1_ps(1.001f)), _mm256_set1_ps(1e-3f));
    done = _mm256_or_ps(done, _mm256_cmp_ps(_mm256_set1_ps(nearH[k]), reach, _CMP_GT_OS));
    const int doneBits = _mm256_movemask_ps(done);
    if (doneBits == 0xff) break;
    const LocalPrim& l = lp[k];
    const __m256 live = _mm256_xor_ps(done, _mm256_castsi256_ps(_mm256_set1_epi32(-1)));
    if (l.kind == Prim::WallK) {
      lanes8::wall8(l, k, rx, ry, rs, live, h);
    } else if (l.kind == Prim::BoxK) {
      lanes8::box8(l, k, rx, ry, ris, live, h);
    } else if (l.kind == Prim::CylK) {
      lanes8::cyl8(l, k, rx, ry, ris, live, h);
    } else {  // a ball: per lane
      spill();
      for (int q = 0; q < 8; ++q) {
        if (doneBits & (1 << q)) continue;
        Hit one;
        one.best = bs[q], one.prim = pr[q], one.face = fc[q], one.nx = nx[q], one.ny = ny[q];
        hitPrim(l, lanes8::rayAt(m, i0 + q), k, one);
        bs[q] = one.best, pr[q] = one.prim, fc[q] = one.face, nx[q] = one.nx, ny[q] = one.ny;
      }
      h.best = _mm256_load_ps(bs), h.nx = _mm256_load_ps(nx), h.ny = _mm256_load_ps(ny);
      h.prim = _mm256_load_si256(reinterpret_cast<const __m256i*>(pr));
      h.face = _mm256_load_si256(reinterpret_cast<const __m256i*>(fc));
    }
  }
  spill();
  for (int q = 0; q < 8; ++q) {
    hits[q].best = bs[q], hits[q].prim = pr[q], hits[q].face = fc[q];
    hits[q].nx = nx[q], hits[q].ny = ny[q];
  }
}

void objectsAvx2(const Renderer::Impl& m, const ObjectScalars& f, const LocalPrim* lp, const Hit* hits, const int* idx,
                 const int* slot, int n, float* col) {
  using lanes8::V;
  static_assert(sizeof(Hit) == 20 && offsetof(Hit, prim) == 4 && offsetof(Hit, face) == 8 && offsetof(Hit, nx) == 12 &&
                offsetof(Hit, ny) == 16, "Hit read as five 32-bit fields");
  static_assert(sizeof(LocalPrim) % 4 == 0, "LocalPrim read by 32-bit gathers");
  constexpr int kPrimWords = sizeof(LocalPrim) / 4;
  const auto* hw = reinterpret_cast<const float*>(hits);
  const auto* hi = reinterpret_cast<const int*>(hits);
  for (int k0 = 0; k0 < n; k0 += 8) {
    // Per lane (gathered: no scalar stores read back as vectors): the ray, the
    // hit and its primitive; the last chunk repeats its last pixel.
    const __m256i at = _mm256_min_epi32(_mm256_add_epi32(_mm256_set1_epi32(k0), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)),
                                        _mm256_set1_epi32(n - 1));
    const __m256i pix = _mm256_i32gather_epi32(idx, at, 4), h5 = _mm256_mullo_epi32(at, _mm256_set1_epi32(5));
    const __m256i primV = _mm256_i32gather_epi32(hi + 1, h5, 4), fc = _mm256_i32gather_epi32(hi + 2, h5, 4);
    const __m256i pw = _mm256_mullo_epi32(primV, _mm256_set1_epi32(kPrimWords));
    const auto* pf = reinterpret_cast<const float*>(lp);
    auto primField = [&](const float& field) {
      return V{_mm256_i32gather_ps(pf + (&field - pf), pw, 4)};
    };
    const V Rx{_mm256_i32gather_ps(m.ux.data(), pix, 4)}, Ry{_mm256_i32gather_ps(m.uy.data(), pix, 4)};
    const V Rs{_mm256_i32gather_ps(m.s.data(), pix, 4)}, B{_mm256_i32gather_ps(hw, h5, 4)};
    const __m256 hnxV = _mm256_i32gather_ps(hw + 3, h5, 4), hnyV = _mm256_i32gather_ps(hw + 4, h5, 4);
    alignas(32) std::int32_t face[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(face), fc);
    const __m256 top = _mm256_castsi256_ps(_mm256_cmpeq_epi32(fc, _mm256_set1_epi32(1)));
    const __m256 ball = _mm256_castsi256_ps(_mm256_cmpeq_epi32(fc, _mm256_set1_epi32(2)));
    const V z = f.camH + Rs * B;  // height of the hit above the floor
    // The normal: the hit's (side), up (top) or from the ball's centre.
    const V P5 = primField(lp[0].p5);
    const V bx = (Rx * B - primField(lp[0].p0)) / P5, by = (Ry * B - primField(lp[0].p1)) / P5;
    const V bz = (Rs * B - primField(lp[0].p4)) / P5;
    const __m256 zero = _mm256_setzero_ps();
    const V nx{_mm256_blendv_ps(_mm256_blendv_ps(hnxV, zero, top), bx.v, ball)};
    const V ny{_mm256_blendv_ps(_mm256_blendv_ps(hnyV, zero, top), by.v, ball)};
    const V nz{_mm256_blendv_ps(_mm256_blendv_ps(zero, _mm256_set1_ps(1.f), top), bz.v, ball)};
    const V dotL = nx * f.toLx + ny * f.toLy + nz * f.toLz;
    const V lam{_mm256_blendv_ps(zero, dotL.v, _mm256_cmp_ps(zero, dotL.v, _CMP_LT_OS))};  // std::max(0, dot)
    // Contact darkening (std::exp per lane, as the per-pixel path calls it).
    alignas(32) float zz[8];
    z.store(zz);
    const auto aoAt = [&](int k) { return face[k] == 2 ? 1.f : 1.f - 0.35f * std::exp(-zz[k] * 30.f); };
    const V ao{_mm256_setr_ps(aoAt(0), aoAt(1), aoAt(2), aoAt(3), aoAt(4), aoAt(5), aoAt(6), aoAt(7))};
    const V hx = Rx * B, hy = Ry * B;
    const V wx = V::splat(f.fcamX) + V::splat(f.fct) * hx - V::splat(f.fst) * hy;
    const V wy = V::splat(f.fcamY) + V::splat(f.fst) * hx + V::splat(f.fct) * hy;
    const V grain = 1.0f + 0.06f * (lanes8::valueNoiseV(wx * 25.f + wy * 13.f, z * 25.f + (wy - wx) * 8.f, 9) - 0.5f);
    const V s = f.gain * (f.amb * ao + f.dif * lam) * grain;
    alignas(32) float c0[8], c1[8], c2[8];
    (primField(lp[0].colour[0]) * s).store(c0), (primField(lp[0].colour[1]) * s).store(c1);
    (primField(lp[0].colour[2]) * s).store(c2);
    for (int k = 0; k < 8 && k0 + k < n; ++k) {
      float* out = col + 3 * slot[k0 + k];
      out[0] = c0[k], out[1] = c1[k], out[2] = c2[k];
    }
  }
}

void floorRowAvx2(const Renderer::Impl& m, const FloorScalars& f, const int* idx, const int* slot, int n, float* col) {
  switch (m.world.floor.texture) {
    case FloorTexture::Plain: lanes8::floorRow<FloorTexture::Plain>(m, f, idx, slot, n, col); break;
    case FloorTexture::Tiles: lanes8::floorRow<FloorTexture::Tiles>(m, f, idx, slot, n, col); break;
    case FloorTexture::Checker: lanes8::floorRow<FloorTexture::Checker>(m, f, idx, slot, n, col); break;
    case FloorTexture::Carpet: lanes8::floorRow<FloorTexture::Carpet>(m, f, idx, slot, n, col); break;
    case FloorTexture::Pattern: lanes8::floorRow<FloorTexture::Pattern>(m, f, idx, slot, n, col); break;
  }
}

int storeRowAvx2(const float* col, const float* vig, const std::int8_t* nz, float noiseScale, int n, cv::Vec3b* px) {
  // Per channel value, the pixel whose vignetting it takes: 0 0 0 1 1 1 2 2 | 2 3 3 3 4 4 4 5 | 5 5 6 6 6 7 7 7.
  const __m256i p0 = _mm256_setr_epi32(0, 0, 0, 1, 1, 1, 2, 2), p1 = _mm256_setr_epi32(2, 3, 3, 3, 4, 4, 4, 5),
                p2 = _mm256_setr_epi32(5, 5, 6, 6, 6, 7, 7, 7);
  const __m256 ns = _mm256_set1_ps(noiseScale);
  int k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m256 vg = _mm256_mul_ps(_mm256_loadu_ps(vig + k), _mm256_set1_ps(255.f));
    const float* c = col + 3 * k;
    const std::int8_t* z = nz + 3 * k;
    const __m256i q0 = lanes8::channels8(_mm256_loadu_ps(c), _mm256_permutevar8x32_ps(vg, p0), z, ns);
    const __m256i q1 = lanes8::channels8(_mm256_loadu_ps(c + 8), _mm256_permutevar8x32_ps(vg, p1), z + 8, ns);
    const __m256i q2 = lanes8::channels8(_mm256_loadu_ps(c + 16), _mm256_permutevar8x32_ps(vg, p2), z + 16, ns);
    // Values are 0..255: packing never saturates. packs/packus work per 128-bit
    // half; the permutes put the 64-bit groups back in order.
    const __m256i w01 = _mm256_permute4x64_epi64(_mm256_packs_epi32(q0, q1), 0xD8);  // q0 (8 x 16), q1 (8 x 16)
    const __m256i w22 = _mm256_permute4x64_epi64(_mm256_packs_epi32(q2, q2), 0xD8);  // q2, q2
    const __m256i bytes = _mm256_permute4x64_epi64(_mm256_packus_epi16(w01, w22), 0xD8);  // q0 q1 q2 q2
    auto* out = reinterpret_cast<std::uint8_t*>(px + k);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm256_castsi256_si128(bytes));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + 16), _mm256_extracti128_si256(bytes, 1));
  }
  return k;
}

bool floorColoursAvx2(const Renderer::Impl& m, const float* x, const float* y, const float* w, int n, float* r, float* g,
                      float* b) {
  if (!rendererAvx2()) return false;
  const FloorScalars f{0.f, 0.f, 1.f, 0.f, nullptr, nullptr};  // world = robot frame
  for (int k0 = 0; k0 < n; k0 += 8) {
    alignas(32) float px[8], py[8], pw[8], c0[8], c1[8], c2[8];
    for (int k = 0; k < 8; ++k) {
      const int at = std::min(k0 + k, n - 1);
      px[k] = x[at], py[k] = y[at], pw[k] = w[at];
    }
    const lanes8::V lx = lanes8::V::load(px), ly = lanes8::V::load(py), lw = lanes8::V::load(pw);
    lanes8::CV c{};
    switch (m.world.floor.texture) {
      case FloorTexture::Plain: c = lanes8::shade8<FloorTexture::Plain>(m, f, lx, ly, lw); break;
      case FloorTexture::Tiles: c = lanes8::shade8<FloorTexture::Tiles>(m, f, lx, ly, lw); break;
      case FloorTexture::Checker: c = lanes8::shade8<FloorTexture::Checker>(m, f, lx, ly, lw); break;
      case FloorTexture::Carpet: c = lanes8::shade8<FloorTexture::Carpet>(m, f, lx, ly, lw); break;
      case FloorTexture::Pattern: c = lanes8::shade8<FloorTexture::Pattern>(m, f, lx, ly, lw); break;
    }
    c.c[0].store(c0), c.c[1].store(c1), c.c[2].store(c2);
    for (int k = 0; k < 8 && k0 + k < n; ++k) r[k0 + k] = c0[k], g[k0 + k] = c1[k], b[k0 + k] = c2[k];
  }
  return true;
}

}  // namespace sightline::sim::render

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif
