#pragma once
// The colour detector's shadow test (issue 8; not public API): the floor in a
// cast shadow or in shade is the lit floor's colour scaled by one factor k of
// the light, so it keeps the floor's chromaticity and its texture; what the RGB
// model calls obstacle but passes the test is floor.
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

// Work images kept by the caller from frame to frame (not reallocated for each frame).
struct ShadowScratch {
  cv::Mat small, smooth;
  cv::Mat1b gray, candidate;
  cv::Mat1f texture, tmp, bright;
  std::vector<std::pair<float, float>> edge;  // (region, edge sharpness) beside the lit floor
  cv::Mat1i label;
  std::vector<int> stack;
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
