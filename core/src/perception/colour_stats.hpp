#pragma once
// Statistics of Clarke's floor colour model (seed 003 ch. 5) shared by the
// model learner and the colour detector (not public API). Components are in
// [0,1]; in HS space component 0 is hue on a circle of circumference 1.
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/perception/detectors.hpp"

namespace sightline::detail {

constexpr float kTwoPi = 6.28318530717958647692f;

// The hue component (in [0,1), circular) differs from the mean by at most 1/2.
inline float hueDelta(float a, float b) {
  float d = std::fabs(a - b);
  return d > 0.5f ? 1.0f - d : d;
}

// A hue step taken the short way round the circle: in [-1/2, 1/2].
inline float shortHueStep(float d) {
  if (d > 0.5f) d -= 1.0f;
  if (d < -0.5f) d += 1.0f;
  return d;
}

// The difference of component k from its mean (wrapped for hue in HS space).
inline float componentDelta(float q, float m, int k, bool hs) { return (k == 0 && hs) ? hueDelta(q, m) : q - m; }

// Chroma space: chromaticity differences count three-fold (a chromaticity
// step of 0.1 at grey is about an RGB step of 0.3 of the brightness).
constexpr float kChromaScale = 3.0f;
// Chroma space, brightness component: 0 while the pixel's brightness is
// between `shadowRatio` and kBrightRatio times the floor's, beyond that the
// square of the log of the excess ratio (a factor e^0.17 ~ 1.2 beyond gives
// about the default threshold 0.03).
constexpr float kBrightRatio = 1.5f;
inline float brightnessTerm(float b, float mean, float shadowRatio) {
  const float q = std::max(b, 0.5f / 255.0f) / std::max(mean, 1.0f / 255.0f);
  const float e = q < shadowRatio ? std::log(q / shadowRatio) : (q > kBrightRatio ? std::log(q / kBrightRatio) : 0.0f);
  return e * e;
}

// Eq. 5.1 for one model-space pixel against one mean / variance (Chroma: the
// chromaticity terms scaled, the brightness term above).
inline float likeness(const cv::Vec3f& q, const cv::Vec3f& m, const cv::Vec3f& v, ColourFloorModel::Space s,
                      float shadowRatio = 0.3f) {
  const bool hs = s == ColourFloorModel::Space::HS;
  if (s == ColourFloorModel::Space::Chroma) {
    float D = brightnessTerm(q[2], m[2], shadowRatio);
    for (int k = 0; k < 2; ++k) {
      const float d = kChromaScale * (q[k] - m[k]);
      D += d * d / (2.0f * v[k] * v[k] + 1.0f);
    }
    return D;
  }
  float D = 0;
  for (int k = 0; k < (hs ? 2 : 3); ++k) {
    const float d = componentDelta(q[k], m[k], k, hs);
    D += d * d / (2.0f * v[k] * v[k] + 1.0f);
  }
  return D;
}

// RGB, brightness-tolerant (colour.brightness_weight w < 1): a change of the
// light (a shadow, the fall-off with distance, vignetting) scales the three
// components together and moves a pixel along the line from black through the
// floor colour m; another material moves it off that line. D is the squared
// distance off the line plus w times the squared step along it (w = 1: the
// squared RGB distance, eq. 5.1 without its denominators, which are ~1 here).
// `bgr` is one 8-bit pixel (B, G, R); m in the same order, in [0,1].
inline float brightnessTolerantD(const cv::Vec3f& p, const cv::Vec3f& m, float w) {
  const float p0 = p[0], p1 = p[1], p2 = p[2];
  const float mm = std::max(m.dot(m), 1e-6f);
  const float s = (p0 * m[0] + p1 * m[1] + p2 * m[2]) / mm;  // the brightness scale of p against m
  const float r0 = p0 - s * m[0], r1 = p1 - s * m[1], r2 = p2 - s * m[2];
  return r0 * r0 + r1 * r1 + r2 * r2 + w * (s - 1.0f) * (s - 1.0f) * mm;
}
inline float brightnessTolerantD(const uchar* bgr, const cv::Vec3f& m, float w) {
  return brightnessTolerantD(cv::Vec3f(bgr[0] / 255.0f, bgr[1] / 255.0f, bgr[2] / 255.0f), m, w);
}

// Mean / variance of the region pixels of a model-space image, single model.
void regionStats(const cv::Mat& space32f3, const cv::Mat1b& region, ColourFloorModel::Space s, cv::Vec3f& mean,
                 cv::Vec3f& var, int& count);
// As regionStats, on an 8-bit BGR (RGB space) or HSV (HS space) image, over `box` only.
void regionStats8(const cv::Mat& img, const cv::Mat1b& region, const cv::Rect& box, ColourFloorModel::Space s,
                  cv::Vec3f& mean, cv::Vec3f& var, int& count);
// As regionStats8, re-estimated `passes` times from the region pixels whose eq. 5.1
// against the current estimate is at most `maxD` (the floor-like majority of the
// region); stops early (keeping the last estimate) when fewer than a third of the
// region's pixels qualify. `scratch` is a work mask of the image's size.
void trimmedRegionStats8(const cv::Mat& img, const cv::Mat1b& region, const cv::Rect& box, ColourFloorModel::Space s,
                         float maxD, int passes, cv::Vec3f& mean, cv::Vec3f& var, int& count, cv::Mat1b& scratch);
ColourFloorModel::Space spaceOf(const ParamValues& p);
// Eq. 5.1 as one table per component of the 8-bit image: D = lut[0][c0] + lut[1][c1] + lut[2][c2].
// Chroma: `shadowRatio` is the darkest shadow tolerated (brightnessTerm).
void fillLut(float lut[3][256], const cv::Vec3f& mean, const cv::Vec3f& var, ColourFloorModel::Space s,
             float shadowRatio = 0.3f);
// BGR 8UC3 -> Chroma space 8UC3: 255 B/(B+G+R), 255 G/(B+G+R), (B+G+R)/3.
void toChroma8(const cv::Mat& bgr, cv::Mat& out);
// Moves `cur` toward `target` by `a`, the short way round for hue (HS component 0).
void blendTowards(cv::Vec3f& cur, const cv::Vec3f& target, float a, bool hueFirst);
// The modes used for D: those at or above the minimum weight (at least the largest); at most 4.
int activeModes(const std::vector<ColourFloorModel::Mode>& modes, double minWeight,
                const ColourFloorModel::Mode* out[4]);
// Up to about `maxSamples` region pixels (inside `box`) as model-space values, N x 1 CV_32FC3.
void subsampleRegion(const cv::Mat& img8, const cv::Mat1b& region, const cv::Rect& box, ColourFloorModel::Space s,
                     int regionCount, int maxSamples, cv::Mat& samples);
// One step of online k-means (hard assignment by eq. 5.1) toward the samples.
void adaptModes(std::vector<ColourFloorModel::Mode>& modes, const cv::Mat& samples, ColourFloorModel::Space s, float a,
                float maxD);

// The threshold rule of the colour detector's floor spread: colour.auto_quantile
// (up to colour.threshold_max) and colour.spread_factor (up to colour.spread_max).
struct SpreadRule {
  double quantile = 0, qMax = 0;
  double factor = 0, fMax = 0;
  float brightnessWeight = 1;  // < 1 (RGB): D is brightnessTolerantD
};
// The threshold from the floor's own spread: eq. 5.1 over the safe region
// (every other row and column of `box`) against the model; the larger of its
// quantile (up to qMax) and `factor` times its median (up to fMax), each when
// on, and never below t. No widening by the median when it exceeds fMax or is
// mostly the region's offset from the model rather than its spread (then the
// region is another surface than the model's floor: a wall filling it).
double regionThreshold(const cv::Mat& src8, const cv::Mat1b& region, const cv::Rect& box, const ColourFloorModel& model,
                       ColourFloorModel::Space s, float shadowRatio, const SpreadRule& rule, double t,
                       std::vector<float>& scratch);

}  // namespace sightline::detail
