// Seed 004 chain (Bonin-Font & Ortiz): tracking, pair selection, IPT
// classification, contact tracing, evidence.
#include "sightline/perception/features/ipt_detector.hpp"

#include <cmath>
#include <limits>

namespace sightline::features {
namespace {
// Parameters read here (checked against the table by a test).
const ChoiceParam kIptAboveHorizon{"ipt.above_horizon"};
const IntParam kIptBandHalfPx{"ipt.band_half_px"};
const DoubleParam kIptBetaM{"ipt.beta_m"};
const DoubleParam kIptCannyHigh{"ipt.canny_high"};
const DoubleParam kIptCannyLow{"ipt.canny_low"};
const DoubleParam kIptCornerQuality{"ipt.corner_quality"};
const DoubleParam kIptEpipolarPx{"ipt.epipolar_px"};
const DoubleParam kIptFbMaxPx{"ipt.fb_max_px"};
const ChoiceParam kIptFeatures{"ipt.features"};
const DoubleParam kIptFloorStopFraction{"ipt.floor_stop_fraction"};
const IntParam kIptFloorStopPx{"ipt.floor_stop_px"};
const IntParam kIptFloorSupportPx{"ipt.floor_support_px"};
const IntParam kIptGapRows{"ipt.gap_rows"};
const IntParam kIptLkLevels{"ipt.lk_levels"};
const IntParam kIptLkWindowPx{"ipt.lk_window_px"};
const IntParam kIptMaxAge{"ipt.max_age"};
const IntParam kIptMaxFeatures{"ipt.max_features"};
const DoubleParam kIptMaxRangeM{"ipt.max_range_m"};
const DoubleParam kIptMinBaselineM{"ipt.min_baseline_m"};
const DoubleParam kIptMinDistancePx{"ipt.min_distance_px"};
const DoubleParam kIptRansacPx{"ipt.ransac_px"};
const DoubleParam kIptRatio{"ipt.ratio"};
const BoolParam kIptRequireEdge{"ipt.require_edge"};
const DoubleParam kIptTargetBaselineM{"ipt.target_baseline_m"};
const DoubleParam kIptTrackErrorPx{"ipt.track_error_px"};
const IntParam kIptWindowHalfHPx{"ipt.window_half_h_px"};
const IntParam kIptWindowHalfWPx{"ipt.window_half_w_px"};
}  // namespace

std::vector<ParamSpec> IptDetector::params() {
  const std::string g = "Features + IPT (Bonin-Font & Ortiz, seed 004)";
  using T = ParamType;
  return {
      {"ipt.enabled", "Feature IPT detector", "", T::Bool, 0, 0, 1, 1,
       "Classify tracked features as floor / obstacle by the inverse perspective transform over two views "
       "(seed 004 sec. 2) and trace obstacle edges down to the floor (sec. 3.1).", g, {}},
      {"ipt.features", "Features", "", T::Choice, 0, 0, 2, 1,
       "Shi-Tomasi corners + pyramidal LK (fast default), ORB, or SIFT as in the paper (slower).", g,
       {"shi_tomasi_lk", "orb", "sift"}},
      {"ipt.max_features", "Max features", "", T::Int, 300, 20, 2000, 10, "Features tracked / detected per frame.", g, {}},
      {"ipt.corner_quality", "Corner quality", "", T::Double, 0.01, 0.001, 0.5, 0.001,
       "Shi-Tomasi quality level: fraction of the strongest corner's response.", g, {}},
      {"ipt.min_distance_px", "Corner spacing", "px", T::Double, 8, 1, 50, 1, "Minimum distance between corners.", g, {}},
      {"ipt.lk_window_px", "LK window", "px", T::Int, 15, 5, 61, 2, "Lucas-Kanade window side.", g, {}},
      {"ipt.lk_levels", "LK pyramid levels", "", T::Int, 2, 0, 6, 1, "Pyramid levels above the full image.", g, {}},
      {"ipt.fb_max_px", "Forward-backward limit", "px", T::Double, 1.0, 0, 10, 0.1,
       "A track whose backward LK does not return within this distance is dropped (0 = no check).", g, {}},
      {"ipt.ratio", "Descriptor ratio", "", T::Double, 0.8, 0.3, 1.0, 0.01,
       "ORB / SIFT: Lowe's ratio test between the best and second-best match.", g, {}},
      {"ipt.beta_m", "Beta (floor disagreement)", "m", T::Double, 0.02, 0.001, 0.5, 0.001,
       "Seed 004 sec. 2/4: a feature whose two floor back-projections differ by more than beta is an obstacle "
       "(paper: 20 mm).", g, {}},
      {"ipt.track_error_px", "Tracking error allowance", "px", T::Double, 1.0, 0, 5, 0.1,
       "Threshold = max(beta, this x floor metres per pixel at the feature): far floor, where one pixel covers "
       "more than beta, is not called obstacle for a sub-pixel tracking error (0 = beta only).", g, {}},
      {"ipt.max_range_m", "Max IPT range", "m", T::Double, 5, 1, 100, 0.5,
       "A feature whose floor point is farther than this is not classified (far / unknown).", g, {}},
      {"ipt.epipolar_px", "Odometry epipolar gate", "px", T::Double, 4, 0, 50, 0.5,
       "Drop matches farther than this (Sampson distance) from the epipolar line predicted by the odometry "
       "(0 = off).", g, {}},
      {"ipt.ransac_px", "RANSAC F threshold", "px", T::Double, 0, 0, 20, 0.1,
       "RANSAC fundamental matrix as in seed 004 sec. 2; its outliers are dropped (0 = off: a floor-dominated "
       "scene makes F degenerate and RANSAC may drop true obstacle features).", g, {}},
      {"ipt.target_baseline_m", "Target baseline", "m", T::Double, 0.05, 0.005, 1.0, 0.005,
       "Pair the current frame with the most recent frame whose camera is at least this far away.", g, {}},
      {"ipt.min_baseline_m", "Minimum baseline", "m", T::Double, 0.02, 0.001, 1.0, 0.005,
       "Below this camera motion there is no pair and no evidence (a stopped robot).", g, {}},
      {"ipt.max_age", "Max pair age", "frames", T::Int, 20, 1, 31, 1, "Oldest frame a pair may use.", g, {}},
      {"ipt.canny_low", "Canny low", "", T::Double, 20, 0, 1000, 1, "Edge map (seed 004 sec. 3.1) low threshold.", g, {}},
      {"ipt.canny_high", "Canny high", "", T::Double, 60, 1, 1000, 1, "Edge map high threshold.", g, {}},
      {"ipt.window_half_w_px", "Edge window half-width", "px", T::Int, 5, 0, 20, 1,
       "Window around an obstacle feature searched for an edge (taller than wide, seed 004 sec. 4).", g, {}},
      {"ipt.window_half_h_px", "Edge window half-height", "px", T::Int, 12, 0, 40, 1,
       "Half-height of the window around an obstacle feature searched for an edge (seed 004 sec. 4).", g, {}},
      {"ipt.gap_rows", "Edge gap", "rows", T::Int, 4, 1, 20, 1,
       "Rows an edge may skip while it is followed down to the floor.", g, {}},
      {"ipt.floor_stop_px", "Floor-feature stop", "px", T::Int, 0, 0, 20, 1,
       "A trace stops at a floor feature within this distance (seed 004 sec. 3.1; 0 = off, the default: features "
       "tracking the floor texture at an obstacle's silhouette stopped traces 10+ rows above the true base on "
       "rendered boxes).", g, {}},
      {"ipt.floor_stop_fraction", "Floor-feature stop margin", "", T::Double, 0.5, 0, 1, 0.05,
       "Only floor features whose disagreement is below this fraction of the threshold stop a trace (the base of "
       "an obstacle also passes the beta test).", g, {}},
      {"ipt.band_half_px", "Contact band half-width", "px", T::Int, 6, 0, 40, 1,
       "Evidence: obstacle in this column band above each contact.", g, {}},
      {"ipt.floor_support_px", "Floor support radius", "px", T::Int, 10, 0, 60, 1,
       "Labels: floor around each floor feature (evidence 0 like neutral).", g, {}},
      {"ipt.require_edge", "Contacts need an edge", "", T::Bool, 1, 0, 1, 1,
       "An obstacle feature with no edge in its window gives no contact (seed 004 sec. 3.1: obstacle points lie "
       "on edges; isolated ones are mostly bad tracks on plain surfaces).", g, {}},
      {"ipt.above_horizon", "Features above horizon", "", T::Choice, 0, 0, 1, 1,
       "A feature whose ray misses the floor cannot lie on it: obstacle (traced down) or unknown (ignored).", g,
       {"obstacle", "unknown"}},
  };
}

ChainParams chainParamsFrom(const ParamValues& v) {
  ChainParams p;
  p.tracker.method = static_cast<FeatureMethod>(v.index(kIptFeatures));
  p.tracker.maxFeatures = v.get(kIptMaxFeatures);
  p.tracker.quality = v.get(kIptCornerQuality);
  p.tracker.minDistance_px = v.get(kIptMinDistancePx);
  p.tracker.lkWindow_px = v.get(kIptLkWindowPx) | 1;
  p.tracker.lkLevels = v.get(kIptLkLevels);
  p.tracker.fbMax_px = v.get(kIptFbMaxPx);
  p.tracker.ratio = v.get(kIptRatio);
  p.ipt.beta_m = v.get(kIptBetaM);
  p.ipt.trackError_px = v.get(kIptTrackErrorPx);
  p.ipt.maxRange_m = v.get(kIptMaxRangeM);
  p.ipt.epipolar_px = v.get(kIptEpipolarPx);
  p.ipt.ransac_px = v.get(kIptRansacPx);
  p.targetBaseline_m = v.get(kIptTargetBaselineM);
  p.minBaseline_m = v.get(kIptMinBaselineM);
  p.maxAge = std::min(v.get(kIptMaxAge), FeatureTracker::kMaxHistory - 1);
  p.contact.cannyLow = v.get(kIptCannyLow);
  p.contact.cannyHigh = v.get(kIptCannyHigh);
  p.contact.windowHalfW_px = v.get(kIptWindowHalfWPx);
  p.contact.windowHalfH_px = v.get(kIptWindowHalfHPx);
  p.contact.gapRows = v.get(kIptGapRows);
  p.contact.floorStop_px = v.get(kIptFloorStopPx);
  p.contact.floorStopFraction = v.get(kIptFloorStopFraction);
  p.contact.bandHalf_px = v.get(kIptBandHalfPx);
  p.contact.floorSupport_px = v.get(kIptFloorSupportPx);
  p.contact.aboveIsObstacle = v.index(kIptAboveHorizon) == 0;
  p.contact.requireEdge = v.get(kIptRequireEdge);
  return p;
}

void IptFeatureChain::reset() {
  tracker_.reset();
  for (auto& p : poses_) p.reset();
  frame_ = -1;
  pairAge_ = 0;
  classified_.clear();
  contacts_.clear();
  contactFloor_.clear();
}

void IptFeatureChain::neutral(const cv::Size& size, const char* reason) {
  pairAge_ = 0;
  pairBaseline_m_ = 0;
  classified_.clear();
  contacts_.clear();
  contactFloor_.clear();
  evidence_.create(size);
  evidence_.setTo(0);
  labels_.create(size);
  labels_.setTo(kLabelNeutral);
  diag_["no_pair"] = 1;
  diag_[reason] = 1;
}

int IptFeatureChain::choosePair(const ChainParams& p, double& baseline_m) const {
  const auto& cur = poses_[frame_ % FeatureTracker::kMaxHistory];
  int fallback = 0;
  double fallbackBase = 0;
  const int maxAge = std::min(p.maxAge, tracker_.frames() - 1);
  for (int age = 1; age <= maxAge; ++age) {
    const auto& ref = poses_[(frame_ - age) % FeatureTracker::kMaxHistory];
    if (!ref) continue;
    const double b = (cur->centre_m - ref->centre_m).norm();
    if (b >= p.targetBaseline_m) {
      baseline_m = b;
      return age;
    }
    if (b >= p.minBaseline_m && b > fallbackBase) fallback = age, fallbackBase = b;
  }
  baseline_m = fallbackBase;
  return fallback;
}

void IptFeatureChain::process(const cv::Mat& gray, const CameraModel& cam, const std::optional<CameraPose3D>& pose,
                              const ChainParams& p) {
  if (frame_ >= 0 && labels_.size() != gray.size()) reset();
  tracker_.push(gray, p.tracker);
  ++frame_;
  poses_[frame_ % FeatureTracker::kMaxHistory] = pose;
  diag_.clear();
  diag_["tracked_features"] = tracker_.currentFeatures();
  if (!pose) return neutral(gray.size(), "no_odometry");
  if (tracker_.frames() < 2) return neutral(gray.size(), "first_frame");
  double baseline = 0;
  const int age = choosePair(p, baseline);
  if (age == 0) return neutral(gray.size(), "no_motion");
  pairAge_ = age;
  pairBaseline_m_ = baseline;
  tracker_.pairs(age, refPx_, curPx_);
  const CameraPose3D& ref = *poses_[(frame_ - age) % FeatureTracker::kMaxHistory];
  classifier_.classify(cam, ref, *pose, refPx_, curPx_, p.ipt, classified_);
  tracer_.trace(gray, classified_, p.contact, contacts_);
  tracer_.evidence(classified_, contacts_, p.contact, evidence_, labels_);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  contactFloor_.resize(contacts_.size());
  for (size_t i = 0; i < contacts_.size(); ++i) {
    const auto f = floorFromPixel(cam, *pose, {double(contacts_[i].contactPx.x), double(contacts_[i].contactPx.y)},
                                  p.ipt.maxRange_m);
    contactFloor_[i] = f ? *f : Eigen::Vector2d(nan, nan);
  }
  int nFloor = 0, nObst = 0, nAbove = 0, nFar = 0, nRej = 0, nTraced = 0;
  for (const ClassifiedFeature& f : classified_) {
    nFloor += f.cls == FeatureClass::Floor;
    nObst += f.cls == FeatureClass::Obstacle;
    nAbove += f.cls == FeatureClass::Above;
    nFar += f.cls == FeatureClass::Far;
    nRej += f.cls == FeatureClass::Rejected;
  }
  for (const Contact& c : contacts_) nTraced += c.traced;
  diag_["no_pair"] = 0;
  diag_["pair_age_frames"] = age;
  diag_["pair_baseline_m"] = baseline;
  diag_["features"] = static_cast<double>(classified_.size());
  diag_["features_floor"] = nFloor;
  diag_["features_obstacle"] = nObst;
  diag_["features_above_horizon"] = nAbove;
  diag_["features_far"] = nFar;
  diag_["features_rejected"] = nRej;
  diag_["contacts"] = static_cast<double>(contacts_.size());
  diag_["contacts_traced"] = nTraced;
}

void IptDetector::reset() {
  chain_.reset();
  featureFloor_.clear();
  contactFloorRobot_.clear();
}

void IptDetector::detect(const DetectorInput& in, Evidence& out) {
  const cv::Mat& gray = *in.gray;
  featureFloor_.clear();
  contactFloorRobot_.clear();
  out.diagnostics.clear();
  if (!in.ground || !in.params) {
    out.map.create(gray.size());
    out.map.setTo(0);
    out.diagnostics["no_pair"] = 1;
    out.diagnostics["no_camera"] = 1;
    return;
  }
  const CameraModel& cam = in.ground->camera();
  std::optional<CameraPose3D> pose;
  if (in.frame && in.frame->odomPose) pose = cameraPoseFromRobot(cam, *in.frame->odomPose);
  chain_.process(gray, cam, pose, chainParamsFrom(*in.params));
  chain_.evidence().copyTo(out.map);
  out.diagnostics = chain_.diagnostics();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const ClassifiedFeature& f : chain_.features()) {
    const auto p = in.ground->pixelToFloor(f.curPx.x, f.curPx.y);
    featureFloor_.push_back(p ? *p : FloorPoint{nan, nan});
  }
  for (const Contact& c : chain_.contacts()) {
    const auto p = in.ground->pixelToFloor(c.contactPx.x, c.contactPx.y);
    contactFloorRobot_.push_back(p ? *p : FloorPoint{nan, nan});
  }
}

}  // namespace sightline::features
