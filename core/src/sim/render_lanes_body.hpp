// No include guard on purpose: the floor texture formulas on lanes, written once
// and included twice — by render_floor.hpp in namespace render::lanes4 (SSE2,
// four pixels) and by render_avx2.cpp in render::lanes8 (AVX2, eight pixels,
// compiled for that target only). Each copy lives in its own namespace, so the
// two instances never share a symbol. The includer defines, in that namespace:
//   V, VI, VM        lane types (floats, int32, comparison mask) with the
//                    operations of render_lanes.hpp (vmin, vmax, vclamp, select,
//                    vsqrt, toFloat, comparisons, none());
//   ifloorV(V)       ifloor() of render_internal.hpp per lane;
//   valueNoiseV(V, V, seed)  valueNoise() per lane.
// Every formula is floorTexture()'s (render_floor.hpp), operation for operation:
// lane by lane the same IEEE single-precision results.

// Three colour channels of the lanes' pixels.
struct CV {
  V c[3];
};
SL_HOT_INLINE CV operator*(const cv::Vec3f& a, V t) { return {{V::splat(a[0]) * t, V::splat(a[1]) * t, V::splat(a[2]) * t}}; }
SL_HOT_INLINE CV operator*(const CV& a, V t) { return {{a.c[0] * t, a.c[1] * t, a.c[2] * t}}; }
// mix() of render_internal.hpp: a + (b - a) * t per channel.
SL_HOT_INLINE CV mixV(const CV& a, const cv::Vec3f& b, V t) {
  return {{a.c[0] + (V::splat(b[0]) - a.c[0]) * t, a.c[1] + (V::splat(b[1]) - a.c[1]) * t,
           a.c[2] + (V::splat(b[2]) - a.c[2]) * t}};
}
SL_HOT_INLINE CV mixV(const CV& a, const CV& b, V t) {
  return {{a.c[0] + (b.c[0] - a.c[0]) * t, a.c[1] + (b.c[1] - a.c[1]) * t, a.c[2] + (b.c[2] - a.c[2]) * t}};
}
SL_HOT_INLINE CV mixV(const cv::Vec3f& a, const cv::Vec3f& b, V t) {
  return {{V::splat(a[0]) + V::splat(b[0] - a[0]) * t, V::splat(a[1]) + V::splat(b[1] - a[1]) * t,
           V::splat(a[2]) + V::splat(b[2] - a[2]) * t}};
}

SL_HOT_INLINE VI hash3V(VI x, VI y, std::uint32_t s) {
  VI h = x * VI::splat(static_cast<std::int32_t>(0x8da6b343u)) ^ y * VI::splat(static_cast<std::int32_t>(0xd8163841u)) ^
         VI::splat(static_cast<std::int32_t>(s * 0xcb1ab31fu));
  h = h ^ h.template shr<16>();
  h = h * VI::splat(0x7feb352d);
  h = h ^ h.template shr<15>();
  h = h * VI::splat(static_cast<std::int32_t>(0x846ca68bu));
  return h ^ h.template shr<16>();
}
SL_HOT_INLINE V hash01V(VI x, VI y, std::uint32_t s) {
  return toFloat(hash3V(x, y, s).template shr<8>()) * (1.0f / 16777216.0f);
}

SL_HOT_INLINE V fadeV(V w, float scale) { return vclamp(1.5f - 2.0f * w / scale, 0.0f, 1.0f); }

SL_HOT_INLINE V pulseIntegralV(V x, float g) {
  const V f = toFloat(ifloorV(x));
  return f * g + vmin(x - f, V::splat(g));
}
SL_HOT_INLINE V filteredPulseV(V u, float g, V w) {
  const V wide = (pulseIntegralV(u + 0.5f * w, g) - pulseIntegralV(u - 0.5f * w, g)) / w;
  const VM narrow = w < V::splat(1e-4f);
  if (narrow.none()) return wide;
  const V f = u - toFloat(ifloorV(u));
  return select(narrow, select(f < V::splat(g), V::splat(1.0f), V::splat(0.0f)), wide);
}

// `fade * 0.xx * (noise - 0.5)` of an octave, computed only when some lane has it.
template <typename Noise>
SL_HOT_INLINE V octaveV(V fadeW, float amp, Noise noise) {
  const VM on = fadeW > 0.0f;
  if (on.none()) return V::splat(0.0f);
  return select(on, amp * (noise() - 0.5f) * fadeW, V::splat(0.0f));
}

template <FloorTexture T>
SL_HOT_INLINE CV floorTextureV(const Floor& f, float isc, V x, V y, V w) {
  const float sc = static_cast<float>(f.scale_m);
  switch (T) {
    case FloorTexture::Plain: {
      const V m = valueNoiseV(x * 2.0f, y * 2.0f, 11) - 0.5f;
      return f.colour * (1.0f + 0.06f * m);
    }
    case FloorTexture::Tiles: {
      const V u = x * isc, v = y * isc, wu = w * isc;
      const float g = 0.035f;
      const V gx = filteredPulseV(u + 0.5f * g, g, wu), gy = filteredPulseV(v + 0.5f * g, g, wu);
      const V grout = 1.0f - (1.0f - gx) * (1.0f - gy);
      const V var = 1.0f + 0.08f * (hash01V(ifloorV(u), ifloorV(v), 7) - 0.5f);
      const V speck = octaveV(fadeV(w, 1.f / 120.f), 0.08f, [&] { return valueNoiseV(x * 120.f, y * 120.f, 3); });
      return mixV(f.colour * (var + speck), f.colour2, grout);
    }
    case FloorTexture::Checker: {
      const V u = x * isc, v = y * isc, wu = w * isc;
      const V a = filteredPulseV(u, 0.5f, wu), b = filteredPulseV(v, 0.5f, wu);
      return mixV(f.colour, f.colour2, a * (1.0f - b) + (1.0f - a) * b);
    }
    case FloorTexture::Carpet:
    case FloorTexture::Pattern: {
      const float csc = T == FloorTexture::Carpet ? sc : 0.06f;
      const float icsc = T == FloorTexture::Carpet ? isc : 1.0f / 0.06f;
      V n = V::splat(0.0f);
      n = n + octaveV(fadeV(w, csc), 0.45f, [&] { return valueNoiseV(x * icsc, y * icsc, 1); });
      n = n + octaveV(fadeV(w, csc * 0.25f), 0.30f, [&] { return valueNoiseV(x * 4.0f * icsc, y * 4.0f * icsc, 2); });
      n = n + octaveV(fadeV(w, 1.f / 600.f), 0.55f, [&] { return valueNoiseV(x * 600.f, y * 600.f, 5); });
      if (T == FloorTexture::Carpet) return mixV(f.colour, f.colour2, vclamp(0.5f + 1.6f * n, 0.f, 1.f));
      const CV base = f.colour * (1.0f + 0.5f * n);
      const V a = (x + y) * isc, b = (x - y) * isc, wu = w * isc;
      const float g = 0.06f;
      const V la = filteredPulseV(a + 0.5f * g, g, wu), lb = filteredPulseV(b + 0.5f * g, g, wu);
      const V fa = a - toFloat(ifloorV(a)) - 0.5f, fb = b - toFloat(ifloorV(b)) - 0.5f;
      const V r = vsqrt(fa * fa + fb * fb);
      const V dot = vclamp((0.14f - r) / vmax(wu, 0.01f) + 0.5f, 0.f, 1.f);
      const V dotFaded = dot + (0.06f - dot) * vclamp(wu * 3.f - 0.3f, 0.f, 1.f);
      const V motif = vclamp(1.0f - (1.0f - la) * (1.0f - lb) + dotFaded, 0.f, 1.f);
      return mixV(base, f.colour2 * (1.0f + 0.3f * n), motif);
    }
  }
  return {{V::splat(f.colour[0]), V::splat(f.colour[1]), V::splat(f.colour[2])}};
}
