#pragma once
// The renderer's eight-pixel floor path (AVX2, render_avx2.cpp), chosen at run
// time when the CPU has AVX2; the four-pixel SSE2 path (render_floor.hpp) is
// the fallback. Both give the per-pixel reference's bits (no FMA, no
// approximations: the same IEEE operations lane by lane).
#include <cstdint>

#include <opencv2/core.hpp>

#include "render_trace.hpp"

namespace sightline::sim::render {

// Does this CPU have AVX2, and do tests allow the path?
bool rendererAvx2();
// Tests: false forces the four-pixel path on an AVX2 CPU (true restores it).
void allowRendererAvx2(bool on);

// The frame's values the floor shading needs.
struct FloorScalars {
  float fcamX, fcamY, fct, fst;
  const ShadePatch *shadeBegin, *shadeEnd;  // moving obstacles' shadow patches
};

// The floor pixels `idx` (indices into the per-pixel tables) eight at a time,
// each exactly as PixelShader::shade() colours it, into col[3 slot[k] ..]
// (interleaved). Only where rendererAvx2().
void floorRowAvx2(const Renderer::Impl& m, const FloorScalars& f, const int* idx, const int* slot, int n, float* col);

// Output bytes of the first pixels of a row, eight at a time, from their
// colours (interleaved), vignetting and noise (3 samples a pixel): the per-pixel
// loop's clamp(c * vig * 255 + nz * scale + 0.5). Returns how many pixels it
// wrote (a multiple of 8, at most n); the caller does the rest.
int storeRowAvx2(const float* col, const float* vig, const std::int8_t* nz, float noiseScale, int n, cv::Vec3b* px);

// Eight rays (pixels i0 .. i0 + 7 of the per-pixel tables) against `list` (as
// trace() takes it), into hits[0..7]: each the Hit trace() gives, normals
// included. Walls, boxes and cylinders on eight lanes at once, balls per lane.
void traceAvx2(const Renderer::Impl& m, std::size_t i0, const std::uint16_t* list, std::size_t n, const LocalPrim* lp,
               const float* nearH, Hit* hits);

// The frame's values an object's shading needs (PixelShader::Scalars).
struct ObjectScalars {
  float fcamX, fcamY, fct, fst, camH, toLx, toLy, toLz, amb, dif, gain;
};

// Colours of n object pixels (idx: indices into the per-pixel tables, hits:
// their Hits, prim >= 0) eight at a time, each exactly as PixelShader::shade()
// colours it, into col[3 slot[k] ..] (interleaved). Ground truth is the caller's.
void objectsAvx2(const Renderer::Impl& m, const ObjectScalars& f, const LocalPrim* lp, const Hit* hits, const int* idx,
                 const int* slot, int n, float* col);

// Lanes of the floor texture and light map for tests (render_avx2.cpp vs the
// per-pixel formulas): n points, colours planar into r, g, b; false without AVX2.
bool floorColoursAvx2(const Renderer::Impl& m, const float* x, const float* y, const float* w, int n, float* r, float* g,
                      float* b);

}  // namespace sightline::sim::render
