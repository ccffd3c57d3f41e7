// Clarke (seed 003) ch. 5: the colour detector — floor colour model learned at
// run time from a safe region, likeness measure eq. 5.1, evidence ramp.
#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "colour_driven.hpp"
#include "colour_shadow.hpp"
#include "colour_stats.hpp"
#include "perception_util.hpp"
#include "safe_region_check.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/perception/lut_sum.hpp"
#include "sightline/perception/mask_kernels.hpp"
#include "sightline/perception/segmenter.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kColourAdaptRate{"colour.adapt_rate"};
const DoubleParam kColourBandFraction{"colour.band_fraction"};
const DoubleParam kColourGuardFraction{"colour.guard_fraction"};
const DoubleParam kColourModeMinWeight{"colour.mode_min_weight"};
const ChoiceParam kColourModel{"colour.model"};
const IntParam kColourModes{"colour.modes"};
const DoubleParam kColourRamp{"colour.ramp"};
const DoubleParam kColourShadowRatio{"colour.shadow_ratio"};
const DoubleParam kColourShadowEvidence{"colour.shadow_evidence"};
const ChoiceParam kColourRegion{"colour.region"};
const DoubleParam kColourThreshold{"colour.threshold"};
const DoubleParam kColourAutoQuantile{"colour.auto_quantile"};
const DoubleParam kColourThresholdMax{"colour.threshold_max"};
const DoubleParam kColourSpreadFactor{"colour.spread_factor"};
const DoubleParam kColourSpreadMax{"colour.spread_max"};
const DoubleParam kColourBrightnessWeight{"colour.brightness_weight"};
const DoubleParam kColourTrapBottomWidth{"colour.trap_bottom_width"};
const DoubleParam kColourTrapTopWidth{"colour.trap_top_width"};
const BoolParam kColourRobustLearning{"colour.robust_learning"};
const BoolParam kColourAdaptFloorOnly{"colour.adapt_floor_only"};
const DoubleParam kColourGuardReleaseDeg{"colour.guard_release_deg"};
const DoubleParam kColourGuardReleaseM{"colour.guard_release_m"};
const DoubleParam kColourDimReference{"colour.dim_reference"};
const BoolParam kColourConnected{"colour.connected"};
const BoolParam kColourRegionCheck{"colour.region_check"};
const BoolParam kColourWallLines{"colour.wall_lines"};
const BoolParam kColourShadowTest{"colour.shadow_test"};
const DoubleParam kColourShadowChroma{"colour.shadow_chroma"};
const DoubleParam kColourShadowBlue{"colour.shadow_blue"};
const DoubleParam kColourShadowTexture{"colour.shadow_texture"};
const DoubleParam kColourShadowStep{"colour.shadow_step"};
const DoubleParam kColourShadowSharpness{"colour.shadow_sharpness"};
}  // namespace

using namespace detail;

cv::Mat1b ColourDetector::safeRegion(const cv::Size& size, const ParamValues& p, const cv::Mat* floorVisible) {
  cv::Mat1b r(size, uchar(0));
  const int h = std::clamp(static_cast<int>(std::lround(p.get(kColourBandFraction) * size.height)), 1,
                           size.height);
  if (p.index(kColourRegion) == 0) {
    r.rowRange(size.height - h, size.height).setTo(255);
  } else {
    const double wt = p.get(kColourTrapTopWidth), wb = p.get(kColourTrapBottomWidth);
    const cv::Point pts[4] = {
        {static_cast<int>(std::lround(size.width * (1 - wb) / 2)), size.height - 1},
        {static_cast<int>(std::lround(size.width * (1 + wb) / 2)) - 1, size.height - 1},
        {static_cast<int>(std::lround(size.width * (1 + wt) / 2)) - 1, size.height - h},
        {static_cast<int>(std::lround(size.width * (1 - wt) / 2)), size.height - h}};
    cv::fillConvexPoly(r, pts, 4, cv::Scalar(255));
  }
  if (floorVisible && !floorVisible->empty()) cv::bitwise_and(r, *floorVisible, r);
  return r;
}

void ColourDetector::reset() {
  model_ = prior_;
  hold_ = {};
  confirmed_ = {};
  regionObstacle_ = 0;
  driven_->reset();
}

bool ColourDetector::releaseHeldModel(bool kept, const std::optional<Pose2D>& pose, const ParamValues& p,
                                      Evidence& out) {
  const double maxTurn = p.get(kColourGuardReleaseDeg) * M_PI / 180, maxDrive = p.get(kColourGuardReleaseM);
  if (!kept || !pose || !std::isfinite(pose->theta_rad) || (!(maxTurn > 0) && !(maxDrive > 0))) {
    hold_ = {};
    return false;
  }
  if (hold_.last) {
    const double step = std::hypot(pose->x_m - hold_.last->x_m, pose->y_m - hold_.last->y_m);
    if (std::isfinite(step) && step < 1.0) hold_.driven_m += step;  // a jump is a glitch, not travel
    hold_.turned_rad += std::abs(std::remainder(pose->theta_rad - hold_.last->theta_rad, 2 * M_PI));
  }
  hold_.last = *pose;
  out.diagnostics["hold_turned_deg"] = hold_.turned_rad * 180 / M_PI;
  if ((maxTurn > 0 && hold_.turned_rad > maxTurn) || (maxDrive > 0 && hold_.driven_m > maxDrive)) {
    hold_ = {};
    return true;
  }
  return false;
}

namespace {

struct Ramp {
  double t, r;
  float lo, inv;  // detail::ramp(D, lo, inv)
  float shadowRatio = 0.3f;  // Chroma space's brightness term
};

// Chroma space with a cap c < 1 on shadow evidence: a pixel that the
// chromaticity model calls floor but the RGB model (the same floor colour,
// brightness included) calls obstacle gets at most c: darker floor of the
// floor's colour is as likely a shadow as a floor-coloured obstacle face, so
// the other detectors (the edge's lowest edge) decide it in the fusion.
void shadowCappedEvidence(const cv::Mat& bgr, const cv::Mat& chroma8, const ColourFloorModel& model, const Ramp& ramp,
                          float cap, cv::Mat1f& map) {
  float lc[3][256], lr[3][256];
  fillLut(lc, model.mean, model.variance, ColourFloorModel::Space::Chroma, ramp.shadowRatio);
  // The model's colour in RGB: B = 3 b c0, G = 3 b c1, R = 3 b - B - G (components in [0,1]).
  const float b3 = 3.0f * model.mean[2];
  const float B = b3 * model.mean[0], G = b3 * model.mean[1];
  fillLut(lr, cv::Vec3f(B, G, std::max(0.0f, b3 - B - G)), cv::Vec3f(0, 0, 0), ColourFloorModel::Space::RGB);
  for (int v = 0; v < bgr.rows; ++v) {
    const uchar* q = bgr.ptr<uchar>(v);
    const uchar* c = chroma8.ptr<uchar>(v);
    float* e = map.ptr<float>(v);
    for (int u = 0; u < bgr.cols; ++u, q += 3, c += 3) {
      const float ec = detail::ramp(lc[0][c[0]] + lc[1][c[1]] + lc[2][c[2]], ramp.lo, ramp.inv);
      const float er = detail::ramp(lr[0][q[0]] + lr[1][q[1]] + lr[2][q[2]], ramp.lo, ramp.inv);
      e[u] = std::max(ec, std::min(er, cap));
    }
  }
}

// Single model: D is a sum of one table lookup per component; multi-modal: one
// table triple per mode, D = min over the modes. Returns the modes used.
int singleModelEvidence(const cv::Mat& src8, const ColourFloorModel& model, ColourFloorModel::Space s, int wantModes,
                        double minModeWeight, const Ramp& ramp, cv::Mat1f& map) {
  const ColourFloorModel::Mode* active[4];
  const int nm = wantModes > 1 && model.modesK == wantModes ? activeModes(model.modes, minModeWeight, active) : 0;
  float luts[4][3][256];
  if (nm == 0) fillLut(luts[0], model.mean, model.variance, s, ramp.shadowRatio);
  for (int j = 0; j < nm; ++j) fillLut(luts[j], active[j]->mean, active[j]->variance, s, ramp.shadowRatio);
  const int n = std::max(nm, 1);
  if (n == 1) {  // the default: no inner loop over modes
    const float(&l)[3][256] = luts[0];
    const float lo = ramp.lo, inv = ramp.inv;
    if (inv == 0.0f) {  // hard step (detail::ramp with inv = 0), the branch out of the loop
      for (int v = 0; v < src8.rows; ++v) {
        const uchar* q = src8.ptr<uchar>(v);
        float* e = map.ptr<float>(v);
        for (int u = 0; u < src8.cols; ++u, q += 3) e[u] = l[0][q[0]] + l[1][q[1]] + l[2][q[2]] > lo ? 1.0f : 0.0f;
      }
      return nm;
    }
    // The ramp folded into the tables: (D - lo) * inv = sum of (l_k * inv), minus lo * inv in the first.
    float scaled[3][256];
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 256; ++i) scaled[k][i] = l[k][i] * inv - (k == 0 ? lo * inv : 0.0f);
    clampedLutSum3(src8, scaled, map);  // min(1, max(0, sum)) per pixel; AVX2 gathers where the CPU has them
    return nm;
  }
  for (int v = 0; v < src8.rows; ++v) {
    const uchar* q = src8.ptr<uchar>(v);
    float* e = map.ptr<float>(v);
    for (int u = 0; u < src8.cols; ++u, q += 3) {
      float D = luts[0][0][q[0]] + luts[0][1][q[1]] + luts[0][2][q[2]];
      for (int j = 1; j < n; ++j) D = std::min(D, luts[j][0][q[0]] + luts[j][1][q[1]] + luts[j][2][q[2]]);
      e[u] = detail::ramp(D, ramp.lo, ramp.inv);
    }
  }
  return nm;
}

// RGB single model with colour.brightness_weight < 1: D per pixel (brightnessTolerantD).
void brightnessTolerantEvidence(const cv::Mat& bgr, const cv::Vec3f& mean, float w, const Ramp& ramp, cv::Mat1f& map) {
  for (int v = 0; v < bgr.rows; ++v) {
    const uchar* q = bgr.ptr<uchar>(v);
    float* e = map.ptr<float>(v);
    for (int u = 0; u < bgr.cols; ++u, q += 3) e[u] = detail::ramp(brightnessTolerantD(q, mean, w), ramp.lo, ramp.inv);
  }
}

// Per-pixel model (Clarke ch. 5.1): eq. 5.1 against each pixel's own mean / variance.
void perPixelEvidence(const cv::Mat& space, const ColourFloorModel& model, ColourFloorModel::Space s,
                      const Ramp& ramp, cv::Mat1f& map) {
  for (int v = 0; v < space.rows; ++v) {
    const cv::Vec3f* q = space.ptr<cv::Vec3f>(v);
    const cv::Vec3f* m = model.meanMap.ptr<cv::Vec3f>(v);
    const cv::Vec3f* var = model.varianceMap.ptr<cv::Vec3f>(v);
    float* e = map.ptr<float>(v);
    for (int u = 0; u < space.cols; ++u) e[u] = detail::ramp(likeness(q[u], m[u], var[u], s, ramp.shadowRatio), ramp.lo, ramp.inv);
  }
}

// Online per-pixel mean and variance inside the region; elsewhere the single model.
void adaptPerPixel(ColourFloorModel& model, const cv::Mat& space, const cv::Mat1b& region, bool hs, float a) {
  for (int v = 0; v < region.rows; ++v) {
    const uchar* rg = region.ptr<uchar>(v);
    const cv::Vec3f* q = space.ptr<cv::Vec3f>(v);
    cv::Vec3f* m = model.meanMap.ptr<cv::Vec3f>(v);
    cv::Vec3f* var = model.varianceMap.ptr<cv::Vec3f>(v);
    uchar* l = model.learned.ptr<uchar>(v);
    for (int u = 0; u < region.cols; ++u) {
      if (!rg[u]) continue;
      for (int k = 0; k < 3; ++k) {
        float d = q[u][k] - m[u][k];
        if (k == 0 && hs) d = shortHueStep(d);
        m[u][k] += a * d;
        if (k == 0 && hs) m[u][0] -= std::floor(m[u][0]);
        var[u][k] += a * (d * d - var[u][k]);
      }
      l[u] = 255;
    }
  }
  cv::Mat1b notLearned;
  cv::bitwise_not(model.learned, notLearned);
  model.meanMap.setTo(cv::Scalar(model.mean[0], model.mean[1], model.mean[2]), notLearned);
  model.varianceMap.setTo(cv::Scalar(model.variance[0], model.variance[1], model.variance[2]), notLearned);
}

// The shadow test (colour_shadow.cpp) with the parameters of the table; after
// the guard and the adaptation, which see shadows as the RGB model does (a
// shadow over the safe region keeps the lit floor's model instead of teaching
// it the shadow's colour).
int shadowTest(const DetectorInput& in, const cv::Mat1b& region, const cv::Vec3f& mean, const cv::Vec3f& var,
               cv::Mat1f& map) {
  const ParamValues& p = *in.params;
  ShadowRule rule;
  rule.minRatio = static_cast<float>(p.get(kColourShadowRatio));
  rule.chroma = static_cast<float>(p.get(kColourShadowChroma));
  rule.blue = static_cast<float>(p.get(kColourShadowBlue));
  rule.texture = static_cast<float>(p.get(kColourShadowTexture));
  rule.step = static_cast<float>(p.get(kColourShadowStep));
  rule.sharpness = static_cast<float>(p.get(kColourShadowSharpness));
  static const std::vector<int> kNoHorizon;
  const bool g = in.ground && in.ground->width() == map.cols && in.ground->height() == map.rows;
  thread_local ShadowScratch scratch;  // work buffers of this call only
  return shadowsToFloor(in.frame->image, mean, var, region, g ? in.ground->horizonRow() : kNoHorizon, rule, map,
                        scratch);
}

}  // namespace

// The ridge-free half-resolution grey image of the region and wall-base checks,
// made once per frame when either is on (empty otherwise).
void ColourDetector::prepareRidgeFree(const DetectorInput& in) {
  const ParamValues& p = *in.params;
  ridgeHalf_.release();
  if (!(p.get(kColourRegionCheck) || p.get(kColourWallLines)) || !in.gray || in.gray->type() != CV_8UC1) return;
  const bool g = in.ground && in.ground->width() == in.gray->cols && in.ground->height() == in.gray->rows;
  static const std::vector<int> kNoHorizon;
  ridgeTop_ = detail::ridgeFreeHalf(*in.gray, g ? in.ground->horizonRow() : kNoHorizon, ridgeHalf_, ridgeTmp_);
}

void ColourDetector::prepareRegion(const DetectorInput& in) {
  const ParamValues& p = *in.params;
  const cv::Size size = in.frame->image.size();
  // The safe region depends only on the size and a few parameters: cache it.
  const std::vector<double> key{static_cast<double>(p.index(kColourRegion)), p.get(kColourBandFraction),
                                p.get(kColourTrapTopWidth), p.get(kColourTrapBottomWidth)};
  if (regionSize_ == size && key == regionKey_) return;
  region_ = safeRegion(size, p, in.floorVisible);
  regionSize_ = size;
  regionKey_ = key;
  regionBox_ = cv::boundingRect(region_);
  // The region at half resolution for the connected-floor check: a half pixel
  // is in it when any of its full-resolution pixels is.
  regionHalf_ = cv::Mat1b::zeros((size.height + 1) / 2, (size.width + 1) / 2);
  for (int v = regionBox_.y; v < regionBox_.y + regionBox_.height; ++v) {
    const uchar* rg = region_.ptr<uchar>(v);
    uchar* h = regionHalf_.ptr<uchar>(v / 2);
    for (int u = regionBox_.x; u < regionBox_.x + regionBox_.width; ++u)
      if (rg[u]) h[u / 2] = 255;
  }
  regionHalfBox_ = cv::boundingRect(regionHalf_);
}

// Learns the model from the safe region when there is none yet (and the
// per-pixel maps when they are wanted but missing).
void ColourDetector::learnIfNeeded(const cv::Mat& src8, ColourFloorModel::Space s, bool perPixel, int wantModes,
                                   double minModeWeight, const RegionStats& rs) {
  const cv::Size size = src8.size();
  if (!model_.valid && rs.count > 0) {
    model_ = ColourFloorModel{};
    model_.space = s;
    model_.mean = rs.mean;
    model_.variance = rs.var;
    model_.valid = true;
    if (wantModes > 1) {
      subsampleRegion(src8, region_, regionBox_, s, rs.count, 3000, samples_);
      model_.modes = learnColourModes(samples_, s, wantModes, minModeWeight);
      model_.modesK = wantModes;
    }
  }
  if (perPixel && model_.valid && model_.meanMap.empty()) {
    model_.meanMap.create(size, CV_32FC3);
    model_.varianceMap.create(size, CV_32FC3);
    model_.meanMap.setTo(cv::Scalar(model_.mean[0], model_.mean[1], model_.mean[2]));
    model_.varianceMap.setTo(cv::Scalar(model_.variance[0], model_.variance[1], model_.variance[2]));
    space_.copyTo(model_.meanMap, region_);
    model_.learned = region_.clone();
  }
}

// Run-time adaptation from the safe region (the modes, the single model and
// the per-pixel maps), unless an obstacle fills it. Returns whether the model was kept.
bool ColourDetector::adapt(const cv::Mat& src8, ColourFloorModel::Space s, bool perPixel, int wantModes,
                           double minModeWeight, const RegionStats& rs, double rate, float maxD, const ParamValues& p,
                           Evidence& out) {
  int obstacleInRegion = 0;
  for (int v = regionBox_.y; v < regionBox_.y + regionBox_.height; ++v) {
    const uchar* rg = region_.ptr<uchar>(v);
    const float* e = out.map.ptr<float>(v);
    for (int u = regionBox_.x; u < regionBox_.x + regionBox_.width; ++u) obstacleInRegion += (rg[u] && e[u] >= 0.5f);
  }
  const double regionObstacle = rs.count > 0 ? static_cast<double>(obstacleInRegion) / rs.count : 0.0;
  out.diagnostics["region_obstacle_fraction"] = regionObstacle;
  regionObstacle_ = regionObstacle;
  const bool keep = regionObstacle > p.get(kColourGuardFraction);
  if (rate <= 0 || rs.count == 0 || keep) return keep;
  RegionStats floorLike = rs;
  if ((p.get(kColourRobustLearning) || p.get(kColourAdaptFloorOnly)) && !perPixel && obstacleInRegion > 0) {
    // Adapt toward the region pixels the model calls floor, not toward what covers part of it.
    cv::compare(out.map, 0.5, inliers_, cv::CMP_LT);
    cv::bitwise_and(inliers_, region_, inliers_);
    RegionStats in;
    regionStats8(src8, inliers_, regionBox_, s, in.mean, in.var, in.count);
    if (in.count > 0) floorLike = in;
  }
  const float a = static_cast<float>(rate);
  const bool hs = s == ColourFloorModel::Space::HS;
  if (wantModes > 1) {
    subsampleRegion(src8, region_, regionBox_, s, rs.count, 3000, samples_);
    if (model_.modesK != wantModes || model_.modes.empty()) {
      // Asked for another number of modes: learn them afresh from this region.
      model_.modes = learnColourModes(samples_, s, wantModes, minModeWeight);
      model_.modesK = wantModes;
    } else {
      adaptModes(model_.modes, samples_, s, a, maxD);
    }
  }
  blendTowards(model_.mean, floorLike.mean, a, hs);
  for (int k = 0; k < 3; ++k) model_.variance[k] += a * (floorLike.var[k] - model_.variance[k]);
  if (perPixel) adaptPerPixel(model_, space_, region_, hs, a);
  return keep;
}

// The safe region's statistics when they are needed (no model yet, or
// adapting); with robust learning and no model, from its floor-like majority.
ColourDetector::RegionStats ColourDetector::safeRegionStats(const cv::Mat& src8, ColourFloorModel::Space s,
                                                            bool perPixel, float maxD, const ParamValues& p) {
  RegionStats rs;
  if (!model_.valid || p.get(kColourAdaptRate) > 0) {
    if (perPixel) regionStats(space_, region_, s, rs.mean, rs.var, rs.count);
    else regionStats8(src8, region_, regionBox_, s, rs.mean, rs.var, rs.count);
  }
  if (p.get(kColourRobustLearning) && !perPixel && !model_.valid && rs.count > 0) {
    RegionStats trimmed = rs;
    trimmedRegionStats8(src8, region_, regionBox_, s, maxD, 2, trimmed.mean, trimmed.var, trimmed.count, inliers_);
    rs.mean = trimmed.mean;
    rs.var = trimmed.var;
  }
  return rs;
}

void ColourDetector::detect(const DetectorInput& in, Evidence& out) {
  const ParamValues& p = *in.params;
  const cv::Mat& bgr = in.frame->image;
  const ColourFloorModel::Space s = spaceOf(p);
  const bool perPixel = p.index(kColourModel) == 1;
  double t = p.get(kColourThreshold);
  const double r = p.get(kColourRamp);
  const float shadowRatio = static_cast<float>(p.get(kColourShadowRatio));
  prepareRegion(in);
  prepareRidgeFree(in);

  // A model in another space or of another size cannot be used: relearn.
  if (model_.valid && (model_.space != s || (!model_.meanMap.empty() && model_.meanMap.size() != bgr.size())))
    model_ = ColourFloorModel{};
  // Single models work on the 8-bit image (BGR, or HSV for HS); the per-pixel
  // model on the float component image.
  cv::Mat src8 = bgr;
  if (s == ColourFloorModel::Space::HS) {
    cv::cvtColor(bgr, work_, cv::COLOR_BGR2HSV);
    src8 = work_;
  } else if (s == ColourFloorModel::Space::Chroma) {
    toChroma8(bgr, work_);
    src8 = work_;
  }
  if (perPixel) toModelSpace(bgr, s, space_);

  // Thresholds for the light: in a dim scene every colour difference shrinks with the light.
  const double dimRef = p.get(kColourDimReference);
  double dimScale = 1;
  if (s == ColourFloorModel::Space::RGB && model_.valid && dimRef > 0) {
    const double b = (model_.mean[0] + model_.mean[1] + model_.mean[2]) / 3;
    const double k = std::clamp(dimRef / std::max(b, 1e-3), 1.0, 4.0);
    dimScale = 1 / (k * k);
    t *= dimScale;
  }
  const double rate = p.get(kColourAdaptRate);
  RegionStats rs = safeRegionStats(src8, s, perPixel, static_cast<float>(t * (1 + r)), p);
  const int wantModes = perPixel ? 1 : p.get(kColourModes);
  const float bw = static_cast<float>(p.get(kColourBrightnessWeight));
  const bool tolerant = !perPixel && s == ColourFloorModel::Space::RGB && wantModes == 1 && bw < 1;
  const double minModeWeight = p.get(kColourModeMinWeight);
  RegionStats beyond;
  const bool blocked = checkRegion(in, src8, s, static_cast<float>(t * (1 + r)), beyond);
  if (blocked) rs = perPixel || wantModes > 1 ? RegionStats{} : beyond;  // never learn the blocking object
  learnIfNeeded(src8, s, perPixel, wantModes, minModeWeight, rs);

  out.map.create(bgr.size());
  out.diagnostics.clear();
  out.diagnostics["dim_scale"] = dimScale;
  out.diagnostics["region_blocked"] = blocked ? 1 : 0;
  if (model_.valid && !blocked && !perPixel && wantModes == 1 &&
      (p.get(kColourAutoQuantile) > 0 || p.get(kColourSpreadFactor) > 0)) {
    const SpreadRule rule{p.get(kColourAutoQuantile), p.get(kColourThresholdMax) * dimScale, p.get(kColourSpreadFactor),
                          p.get(kColourSpreadMax) * dimScale, tolerant ? bw : 1.0f};
    t = regionThreshold(src8, region_, regionBox_, model_, s, shadowRatio, rule, t, thresholdScratch_);
    out.diagnostics["threshold"] = t;
  }
  Ramp ramp{t, r, static_cast<float>(t * (1 - r)), r > 0 ? static_cast<float>(1.0 / (2 * r * t)) : 0.0f};
  ramp.shadowRatio = shadowRatio;
  if (!model_.valid) {  // empty safe region (e.g. all above the horizon): no opinion
    out.map.setTo(0);
    if (blocked) markBlockedBand(in, out);
    out.diagnostics["model_valid"] = 0;
    return;
  }
  // Eq. 5.1 and the ramp to evidence.
  const float cap = static_cast<float>(p.get(kColourShadowEvidence));
  if (!perPixel && s == ColourFloorModel::Space::Chroma && wantModes == 1 && cap > 0) {
    shadowCappedEvidence(bgr, src8, model_, ramp, cap, out.map);
    promoteUprightShadows(in, cap, out);
  }
  else if (!perPixel && tolerant) brightnessTolerantEvidence(src8, model_.mean, bw, ramp, out.map);
  else if (!perPixel)
    out.diagnostics["modes"] = singleModelEvidence(src8, model_, s, wantModes, minModeWeight, ramp, out.map);
  else perPixelEvidence(space_, model_, s, ramp, out.map);
  if (!perPixel && s == ColourFloorModel::Space::RGB && wantModes == 1 && !tolerant)
    applyDrivenOver(in, src8, !blocked, ramp.lo, ramp.inv, static_cast<float>(t * (1 + r)), out);

  // The shadow test sees the model the evidence was computed with (adapt moves it).
  const cv::Vec3f shadowMean = model_.mean, shadowVar = model_.variance;
  bool keep =
      blocked || adapt(src8, s, perPixel, wantModes, minModeWeight, rs, rate, static_cast<float>(t * (1 + r)), p, out);
  // The confirmed model (colour.confirm_m): Clarke's single RGB model, adapting.
  const bool confirmable = !perPixel && s == ColourFloorModel::Space::RGB && wantModes == 1 && !tolerant && rate > 0;
  if (confirmable && keep && !blocked && restoreConfirmed(src8, regionObstacle_, p, out)) {
    keep = false;
    hold_ = {};
  }
  followConfirmed(in.odomPose, confirmable && !keep && !blocked, regionObstacle_, static_cast<float>(t), p, out);
  // Held through a large turn (not for a blocked band: the check saw the object): the
  // next frame learns afresh. A model learned offline and never adapted stays.
  if (rate > 0 && releaseHeldModel(keep && !blocked, in.odomPose, p, out)) {
    model_.valid = false;
    out.diagnostics["model_released"] = 1;
    keep = false;
  }
  if (!perPixel && s == ColourFloorModel::Space::RGB && p.get(kColourShadowTest))
    out.diagnostics["shadow_px"] = shadowTest(in, region_, shadowMean, shadowVar, out.map);
  if (blocked) markBlockedBand(in, out);
  markWallBases(in, out);
  if (p.get(kColourConnected)) keepConnectedFloor(in, out);
  out.diagnostics["model_valid"] = 1;
  out.diagnostics["model_kept"] = keep ? 1 : 0;
  for (int k = 0; k < 3; ++k) {
    out.diagnostics["mean" + std::to_string(k)] = model_.mean[k];
    out.diagnostics["variance" + std::to_string(k)] = model_.variance[k];
  }
}

}  // namespace sightline
