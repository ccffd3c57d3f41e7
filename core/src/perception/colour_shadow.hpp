#pragma once
// The colour detector's shadow test (issue 8; not public API): the floor in a
// cast shadow or in shade is the lit floor's colour scaled by one factor k of
// the light, so it keeps the floor's chromaticity and its texture; what the RGB
// model calls obstacle but passes the test is floor.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace sightline::detail {

struct ShadowRule {
  float minRatio = 0.3f;   // darkest shadow: brightness / the floor's (colour.shadow_ratio)
  float maxRatio = 1.0f;   // a shadow is never brighter than the lit floor
  float chroma = 0.03f;    // chromaticity tolerance (colour.shadow_chroma)
  float blue = 0.0f;       // extra blue chromaticity of bluish ambient light (colour.shadow_blue)
  float texture = 0.5f;    // least relative texture against the floor's; 0 = no texture check (colour.shadow_texture)
  float step = 0.08f;      // relative brightness step between two surfaces (colour.shadow_step)
  float sharpness = 0.5f;  // largest median edge sharpness toward the lit floor (colour.shadow_sharpness)
};

// A region of one surface among the candidates.
struct RegionSummary {
  int count = 0;     // pixels
  int textured = 0;  // those with the floor's texture (at least the floor's times rule.texture)
};

// shadowColour without divisions (the test of the smoothed half pixels and of
// the pixels of a shadow),, on integer B G R (0..255) summing to S: the same conditions multiplied by S (equal up to float rounding at the limits).
struct ColourTest {
  float lo = 0, hi = 0;  // the range of S (k in [minRatio, maxRatio])
  float share[3] = {};   // the floor's chromaticity
  float chroma = 0, blue = 0;
  float noise = 0;       // the spread term of the tolerance, times S
  bool pass(int q0, int q1, int q2) const {
    const float S = static_cast<float>(q0 + q1 + q2);
    if (!(S >= 1.0f) || S < lo || S > hi) return false;
    float d0 = q0 - share[0] * S, d1 = q1 - share[1] * S, d2 = q2 - share[2] * S;
    const float tint = std::clamp(d0, 0.0f, blue * S);
    d0 -= tint;
    d1 += 0.5f * tint;
    d2 += 0.5f * tint;
    const float tol = chroma * S + noise;
    return std::fabs(d0) <= tol && std::fabs(d1) <= tol && std::fabs(d2) <= tol;
  }
};


// Row kernels (colour_shadow_rows.cpp): with `simd` and a CPU with AVX2 eight
// or sixteen pixels at a time, bit for bit the plain loops' results.
bool shadowRowsUseAvx2();
// c[i] = 1 when any of e0[2i], e0[2i + 1], e1[2i], e1[2i + 1] is above 0, else
// 0, for i < pairs; returns whether any is 1.
int evidenceRow(const float* e0, const float* e1, int pairs, uchar* c, bool simd);
// h[i] = p[i] + p[i + 3] + p[i + 6] for i < n (three-channel neighbours).
void hsum3Row(const uchar* p, int n, ushort* h, bool simd);
// d[i] = (a[i] + b[i] + c[i] + 4) / 9, the rounded mean of nine (sums up to 9 * 255).
void mean9Row(const ushort* a, const ushort* b, const ushort* c, int n, uchar* d, bool simd);
// For the n BGR pixels q: S[u] = B + G + R; cand[u] (unless cand is null)
// stays 255 when it was nonzero and t.pass holds, else 0. Returns whether any stays.
int candidateRow(const uchar* q, int n, const ColourTest& t, uchar* cand, ushort* S, bool simd);
// h[i] = a[i] + b[i] + c[i] for i < n.
void columnSum3Row(const uchar* a, const uchar* b, const uchar* c, int n, ushort* h, bool simd);
// d[i] = |9 g[i] - (p[i] + p[i + 1] + p[i + 2])| for i < n (sums up to 9 * 255).
void deviationRow(const ushort* p, const uchar* g, int n, ushort* d, bool simd);
// h[i] = p[i] + ... + p[i + 6] for i < n (the sums must fit 16 bits).
void sum7Row(const ushort* p, int n, ushort* h, bool simd);
// t[u] = (sum of hd[0..6][u] / 441) / max(sum of hg[0..6][u] / 49, 2), for
// every u or (`need` not null) at least where need[u] is nonzero.
void textureRow(const ushort* const* hd, const ushort* const* hg, int n, const uchar* need, float* t, bool simd);

// Work images and lists kept by the caller from frame to frame (not
// reallocated for each frame); only the rows a frame needs are written.
struct ShadowScratch {
  cv::Mat small, smooth;             // half image, its 3 x 3 smoothing (BGR)
  cv::Mat1b gray, candidate;         // half grey image; candidates (evidence, then colour)
  cv::Mat1w sum;                     // B + G + R of the smoothed half image
  cv::Mat1w hsum, gsum;              // the texture's horizontal sums
  cv::Mat1i label;                   // provisional region labels
  cv::Mat1f texture;
  std::vector<int> horizonHalf, parentR, parentB, region, blob, regionBlob, atHorizon;
  std::vector<int> edgeStart, cursor, bins;
  std::vector<ushort> hrows, pad16;
  std::vector<uchar> pad8;
  std::vector<std::pair<int, float>> edge;  // (blob, edge sharpness) beside the lit floor
  std::vector<float> edgeSorted, values;
  std::vector<RegionSummary> summary;
  std::vector<unsigned char> soft, shadow;
  int blobs = 0;
  bool simd = true;  // the AVX2 row kernels when the CPU has them (false: the plain loops)
};

// The test on `map` (the RGB evidence, frame size): at half resolution, the
// pixels with evidence above 0 whose colour is the floor's (`floorBgr`, B G R
// in [0,1], spread `floorVar`) scaled by k in [minRatio, maxRatio] form
// regions of one surface (no brightness step above rule.step between
// neighbours), and touching regions form blobs (a shadow's core and the rings
// of its penumbra). A region is a shadow on the floor unless its blob reaches
// the horizon (an upright face rises to it; a shadow lying on the floor never
// does), it is smoother than the floor (`region` is the safe region, the floor's
// texture and grain reference), or its blob's edge toward the lit floor is
// sharp (an object's outline, not a penumbra). Each shadow pixel that passes
// the colour test itself gets evidence 0. `horizon` (per column, the first
// floor row) may be empty: then nothing is known to rise. Returns the number
// of full-resolution pixels made floor; bad input (an empty or non-BGR image,
// a map of another size) changes nothing.
int shadowsToFloor(const cv::Mat& bgr, const cv::Vec3f& floorBgr, const cv::Vec3f& floorVar, const cv::Mat1b& region,
                   const std::vector<int>& horizon, const ShadowRule& rule, cv::Mat1f& map, ShadowScratch& s);

// The pixel part of the test, for one smoothed pixel (B G R in [0,1]) against
// the floor colour: true when it is the floor colour scaled by k within the
// rule's range. `noise` widens the chromaticity tolerance (the floor's spread
// relative to the pixel's brightness).
bool shadowColour(const cv::Vec3f& p, const cv::Vec3f& floorBgr, float noise, const ShadowRule& rule);

}  // namespace sightline::detail
