// Geometric verification of the appearance mask (see floor_verifier.hpp).
#include "sightline/perception/two_frame/floor_verifier.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace sightline::two_frame {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kConsistentPx{"geometry.consistent_px"};
const DoubleParam kMaxRangeM{"geometry.max_range_m"};
const DoubleParam kMinGradient{"geometry.min_gradient"};
const DoubleParam kMinHeightM{"geometry.min_height_m"};
const DoubleParam kMinParallaxPx{"geometry.min_parallax_px"};
const DoubleParam kMinResidual{"geometry.min_residual"};
const DoubleParam kRefineMaxShiftM{"geometry.refine_max_shift_m"};
const DoubleParam kRefineMaxTurnDeg{"geometry.refine_max_turn_deg"};
const IntParam kSearchPx{"geometry.search_px"};
const DoubleParam kViolationPx{"geometry.violation_px"};
const IntParam kWorkingWidthPx{"geometry.working_width_px"};

constexpr int kMaxPointsPerColumn = 8;
constexpr int kMargin = 2;  // working rows around a run searched for evidence
constexpr double kResolvablePx = 1.0;  // working pixels of motion the consistency test resolves
constexpr int kGapRows = 6;  // longest stretch without evidence a demotion crosses (working rows)

cv::Vec3d toVec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

struct FloorVerifier::Settings {
  const CameraModel* cam = nullptr;
  double scale = 1;
  float minGradient = 6, consistentPx = 0.3f, violationPx = 1.5f, minResidual = 12;
  double minHeight_m = 0.03, minParallax_px = 4;  // minParallax in working pixels
  double maxRange_m = 3.0;
  int search = 10, back = 2;
};

// Per working column: the raised points found in it (row of the point, row of
// its floor contact).
struct FloorVerifier::Column {
  int base = -1;       // nearest (largest) contact row of a raised point, -1 none
  int pointRow = -1;   // the point giving it
  int raised = 0;
};

std::vector<ParamSpec> FloorVerifier::params() {
  const std::string g = "Geometric verification (seeds 002, 004)";
  std::vector<ParamSpec> s{
      {"geometry.verify", "Verify with the floor homography", "", ParamType::Bool, 0, 0, 1, 1,
       "With odometry and a moving robot: warp a reference frame onto this one by the floor homography; appearance "
       "obstacles that lie in the floor plane (shadows, grout, pattern) become floor, structure that breaks the "
       "homography becomes obstacle down to its measured floor contact, whatever its colour. Without a usable pair "
       "(no odometry, stopped, turning) the appearance result stands.",
       g, {}},
      {"geometry.working_width_px", "Working width", "px", ParamType::Int, 320, 80, 1920, 16,
       "The verification runs on undistorted images of this width.", g, {}},
      {"geometry.min_gradient", "Structure gradient", "grey/px", ParamType::Double, 6, 1, 100, 0.5,
       "A pixel with a grey-level gradient at least this (after a 3x3 blur) carries evidence for the floor plane.",
       g, {}},
      {"geometry.consistent_px", "Consistent motion", "px", ParamType::Double, 0.3, 0.05, 5, 0.05,
       "A structured pixel whose residual against the warped reference is below this many pixels of motion at its "
       "gradient (plus 3 grey levels of noise) moves as the floor.",
       g, {}},
      {"geometry.violation_px", "Violating motion", "px", ParamType::Double, 1.5, 0.2, 10, 0.1,
       "A pixel whose residual exceeds this many pixels of motion at its gradient breaks the floor homography.", g, {}},
      {"geometry.min_residual", "Violation residual", "grey levels", ParamType::Double, 12, 1, 255, 1,
       "... and exceeds this many grey levels (noise, lighting).", g, {}},
      {"geometry.max_range_m", "Verification range", "m", ParamType::Double, 3.0, 0.5, 20, 0.1,
       "Only pixels seeing the floor within this range are searched for raised points (beyond it a pixel of "
       "parallax is too little height information), and raised points farther than this are ignored.",
       g, {}},
      {"geometry.search_px", "Parallax search", "px", ParamType::Int, 10, 2, 40, 1,
       "Epipolar search range (working pixels) for measuring the parallax of a violating pixel.", g, {}},
      {"geometry.min_height_m", "Raised point height", "m", ParamType::Double, 0.03, 0.005, 0.5, 0.005,
       "A measured point at least this high above the floor is an obstacle point.", g, {}},
      {"geometry.min_parallax_px", "Testable parallax", "px", ParamType::Double, 4.0, 0.2, 20, 0.1,
       "An appearance obstacle is called flat only if its top, were it standing up, would move at least this much "
       "(camera pixels) against the floor: too short or too far to test, it keeps its appearance verdict.",
       g, {}},
  };
  for (auto& p : pairParamSpecs("geometry", g)) s.push_back(p);
  // The pixel cap of the refinement is measured at the corners of the aligned
  // floor region, where a few millimetres of odometry error near the robot are
  // ten pixels and more: the verifier bounds the correction where odometry
  // errs, in the pose, and lets the pixel cap only catch a runaway.
  for (auto& p : refineParamSpecs("geometry", g, Refinement::Planar)) {
    if (p.key == "geometry.refine_max_correction_px") p.def = 30;
    s.push_back(p);
  }
  s.push_back({"geometry.refine_max_shift_m", "Largest pose correction", "m", ParamType::Double, 0.008, 0, 0.1, 0.001,
               "A refinement that moves the reference pose farther than this from its odometry (more than odometry "
               "errs over one pair baseline) has aligned to something else than the floor (a table, a wall): the "
               "odometry homography is used instead.",
               g, {}});
  s.push_back({"geometry.refine_max_turn_deg", "Largest heading correction", "deg", ParamType::Double, 0.3, 0, 10,
               0.1, "... or turns it by more than this.", g, {}});
  return s;
}

void FloorVerifier::updateGeometry(const CameraModel& cam, double maxRange_m) {
  const cv::Size ws = pair_.maps().workingSize();
  const double sc = pair_.maps().scale();
  if (ws == geomSize_ && sc == geomScale_ && camPos_ == toVec(cam.positionInRobot()) && geomRange_ == maxRange_m)
    return;
  geomRange_ = maxRange_m;
  geomSize_ = ws;
  geomScale_ = sc;
  const cv::Matx33d k(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  kS_ = scaleMatrix(sc) * k;
  kInv_ = kS_.inv();
  const Eigen::Matrix3d r = cam.robotFromCamera();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      robotFromCam_(i, j) = r(i, j);
      camFromRobot_(j, i) = r(i, j);
    }
  camPos_ = toVec(cam.positionInRobot());
  // First row per column whose ray points down by at least 0.02 (as validRegion).
  floorTop_.assign(ws.width, ws.height);
  for (int u = 0; u < ws.width; ++u)
    for (int v = 0; v < ws.height; ++v) {
      const cv::Vec3d d = robotFromCam_ * (kInv_ * cv::Vec3d(u, v, 1));
      if (d[2] / cv::norm(d) <= -0.02) {
        floorTop_[u] = v;
        break;
      }
    }
  // First row per column whose floor point is within range.
  rangeTop_.assign(ws.width, ws.height);
  for (int u = 0; u < ws.width; ++u)
    for (int v = floorTop_[u]; v < ws.height; ++v) {
      const cv::Vec3d d = robotFromCam_ * (kInv_ * cv::Vec3d(u, v, 1));
      if (d[2] >= -1e-9) continue;
      const double t = -camPos_[2] / d[2];
      if (std::hypot(camPos_[0] + t * d[0], camPos_[1] + t * d[1]) <= maxRange_m) {
        rangeTop_[u] = v;
        break;
      }
    }
}

void FloorVerifier::classifyPixels(const Settings& s) {
  const cv::Mat& cur = pair_.currentGray();
  const cv::Size ws = cur.size();
  cv::warpPerspective(pair_.reference(last_).gray, warped_, cv::Mat(last_.H), ws, cv::INTER_LINEAR,
                      cv::BORDER_REPLICATE);
  pair_.validRegion(*s.cam, last_.H, valid_);
  cv::blur(cur, curBlur_, cv::Size(3, 3));
  cv::blur(warped_, refBlur_, cv::Size(3, 3));
  state_.create(ws);
  state_.setTo(None);
  grad_.create(ws);
  grad_.setTo(0);
  for (int v = 1; v + 1 < ws.height; ++v) {
    const uchar* c = curBlur_.ptr<uchar>(v);
    const uchar* up = curBlur_.ptr<uchar>(v - 1);
    const uchar* dn = curBlur_.ptr<uchar>(v + 1);
    const uchar* w = refBlur_.ptr<uchar>(v);
    const uchar* ok = valid_.ptr<uchar>(v);
    uchar* st = state_.ptr<uchar>(v);
    uchar* gr = grad_.ptr<uchar>(v);
    for (int u = 1; u + 1 < ws.width; ++u) {
      if (!ok[u]) continue;
      const float gx = 0.5f * std::abs(c[u + 1] - c[u - 1]), gy = 0.5f * std::abs(dn[u] - up[u]);
      const float g = std::max(gx, gy) + 0.4f * std::min(gx, gy);  // ~ |gradient|
      gr[u] = cv::saturate_cast<uchar>(g);
      const float r = static_cast<float>(std::abs(c[u] - w[u]));
      if (r >= std::max(s.minResidual, s.violationPx * g)) st[u] = Violating;
      else if (g >= s.minGradient && r <= s.consistentPx * g + 3.0f) st[u] = Consistent;
    }
  }
  // A violation counts where at least 3 of its 3x3 neighbourhood violate (noise is isolated).
  cv::compare(state_, Violating, support_, cv::CMP_EQ);
  cv::boxFilter(support_, tmp_, CV_16U, cv::Size(3, 3), cv::Point(-1, -1), false);
  support_.setTo(0, tmp_ < 3 * 255);
}

// The 3-D point (current robot frame) of working pixel (u, v) from its
// parallax along the epipolar line in the warped reference, and the pixel of
// the floor point below it. False when the match is not reliable.
bool FloorVerifier::measurePoint(const Settings& s, int u, int v, cv::Point3d& point, cv::Point2d& base) const {
  const cv::Vec2f dir = epipolarDirection(last_.epipole, u, v);
  const int w = curBlur_.cols, h = curBlur_.rows;
  if (u < 2 || v < 2 || u >= w - 2 || v >= h - 2) return false;
  const int n = s.search + s.back + 1;
  auto& cost = const_cast<std::vector<float>&>(costs_);
  cost.assign(n, std::numeric_limits<float>::infinity());
  int best = -1;
  for (int i = 0; i < n; ++i) {
    const int st = i - s.back;
    const int uu = u + static_cast<int>(std::lround(st * dir[0])), vv = v + static_cast<int>(std::lround(st * dir[1]));
    if (uu < 2 || vv < 2 || uu >= w - 2 || vv >= h - 2) continue;
    int sum = 0;
    for (int j = -2; j <= 2; ++j) {
      const uchar* a = curBlur_.ptr<uchar>(v + j) + u;
      const uchar* b = refBlur_.ptr<uchar>(vv + j) + uu;
      for (int k = -2; k <= 2; ++k) sum += std::abs(a[k] - b[k]);
    }
    cost[i] = sum / 25.0f;
    if (best < 0 || cost[i] < cost[best]) best = i;
  }
  // A clear minimum inside the range, well below the floor hypothesis (step 0)
  // and unique (periodic texture, aliasing far away give several).
  if (best <= 0 || best >= n - 1 || cost[best] > 10.0f || !(cost[best] < 0.6f * cost[s.back])) return false;
  for (int i = 0; i < n; ++i)
    if (std::abs(i - best) > 1 && cost[i] < 1.0f + 1.5f * cost[best]) return false;
  const float cm = cost[best - 1], cp = cost[best + 1];
  const float den = cm - 2 * cost[best] + cp;
  const double sub = (std::isfinite(cm) && std::isfinite(cp) && den > 1e-6f) ? 0.5 * (cm - cp) / den : 0.0;
  const double step = (best - s.back) + sub;
  // The point on the ray P(t) = C + t d appears in the warped reference at
  // q(t) = H K_ref (P_ref(t)), linear in t; solve dir . x(t) = dir . p + step.
  const cv::Vec3d d = robotFromCam_ * (kInv_ * cv::Vec3d(u, v, 1));
  const cv::Matx33d m = planarMotion(last_.curPose, last_.refPose);  // current robot frame -> reference
  const cv::Matx33d lin(m(0, 0), m(0, 1), 0, m(1, 0), m(1, 1), 0, 0, 0, 1);
  const cv::Vec3d cRef(m(0, 0) * camPos_[0] + m(0, 1) * camPos_[1] + m(0, 2),
                       m(1, 0) * camPos_[0] + m(1, 1) * camPos_[1] + m(1, 2), camPos_[2]);
  const cv::Matx33d proj = last_.H * kS_ * camFromRobot_;
  const cv::Vec3d q0 = proj * (cRef - camPos_), q1 = proj * (lin * d);
  // Height for a parallax of `st` steps (NaN when the ray does not meet it).
  auto solve = [&](double st, cv::Vec3d& p) {
    const double k = dir[0] * u + dir[1] * v + st;
    const double den2 = dir[0] * q1[0] + dir[1] * q1[1] - k * q1[2];
    if (std::abs(den2) < 1e-12) return false;
    const double t = (k * q0[2] - dir[0] * q0[0] - dir[1] * q0[1]) / den2;
    if (!(t > 0)) return false;
    p = camPos_ + t * d;
    return true;
  };
  cv::Vec3d p, pLow;
  if (!solve(step, p)) return false;
  // Raised only if it still is with one step less parallax (a far point's
  // height is too uncertain to tell), below the camera and within range.
  const bool sure = solve(step - 1.0, pLow) && pLow[2] >= s.minHeight_m;
  point = {p[0], p[1], sure ? p[2] : std::min(p[2], 0.0)};
  if (p[2] > 0.95 * camPos_[2] || std::hypot(p[0], p[1]) > s.maxRange_m) point.z = std::min(p[2], 0.0);
  const cv::Vec3d b = kS_ * (camFromRobot_ * (cv::Vec3d(p[0], p[1], 0) - camPos_));
  if (b[2] <= 1e-9) return false;
  base = {b[0] / b[2], b[1] / b[2]};
  return true;
}

// How far (working pixels) the top of a run [top, bottom] in column u would
// move against the floor homography if it were a vertical face standing on
// the floor at its bottom row.
double FloorVerifier::standingParallax(int u, int top, int bottom) const {
  const cv::Vec3d db = robotFromCam_ * (kInv_ * cv::Vec3d(u, bottom, 1));
  if (db[2] >= -1e-9) return 0;
  const cv::Vec3d xb = camPos_ + (-camPos_[2] / db[2]) * db;
  const cv::Vec3d da = robotFromCam_ * (kInv_ * cv::Vec3d(u, top, 1));
  const double n2 = da[0] * da[0] + da[1] * da[1];
  if (n2 < 1e-12) return 0;
  const double ta = ((xb[0] - camPos_[0]) * da[0] + (xb[1] - camPos_[1]) * da[1]) / n2;
  const cv::Vec3d pt = camPos_ + ta * da;
  const cv::Matx33d m = planarMotion(last_.curPose, last_.refPose);
  const cv::Vec3d pr(m(0, 0) * pt[0] + m(0, 1) * pt[1] + m(0, 2), m(1, 0) * pt[0] + m(1, 1) * pt[1] + m(1, 2), pt[2]);
  const cv::Vec3d q = last_.H * (kS_ * (camFromRobot_ * (pr - camPos_)));
  if (q[2] <= 1e-9) return 0;
  return std::hypot(q[0] / q[2] - u, q[1] / q[2] - top);
}

void FloorVerifier::verifyColumn(const Settings& s, int u, Column& c) {
  const int h = state_.rows;
  const int top = std::min(floorTop_[u], h - 1);
  auto mark = [&](cv::Mat1b& m, int a, int b) {
    for (int v = std::max(0, a); v <= std::min(h - 1, b); ++v) m(v, u) = 255;
  };
  // Promote: from each corroborated raised point down to its floor contact.
  if (c.base >= 0) mark(promote_, c.pointRow, c.base);
  // The appearance runs of the column, nearest first. A run standing on the
  // floor at its bottom row b would show parallax growing with height, so
  // floor-consistent structure at a row r where that parallax would be
  // testable (>= min_parallax_px), with no violation between r and b, says the
  // run is flat up to r (a shadow, grout, pattern). Consistent structure proves
  // little about rows far from it (a low obstacle in between could hide in an
  // untextured stretch), so:
  //   a run with floor above it is floor when nothing in it violates and its
  //     top boundary is consistent (the whole blob moves with the floor);
  //   a run reaching the horizon is floor from b up to where consistent
  //     evidence, never more than kGapRows apart, ends;
  //   in front of a measured contact, a run without violation is floor.
  // Runs at or above a measured contact belong to that obstacle.
  const int nearLimit = c.base >= 0 ? c.base + kMargin : -1;
  for (int v = h - 1; v >= top;) {
    if (!maskW_(v, u)) {
      --v;
      continue;
    }
    const int b = v;
    while (v >= top && maskW_(v, u)) --v;
    const int a = v + 1;
    if (b <= nearLimit) break;
    const bool bounded = c.base < 0 && a > top + kMargin;
    const int hi = c.base >= 0 ? std::max(a, nearLimit + 1) : bounded ? a - kMargin : a;
    int rc = -1, last = std::min(h - 1, b + kMargin);
    bool violated = false, gap = false;
    for (int r = last; r >= hi && !violated && !gap; --r) {
      violated = support_(r, u) != 0;
      if (!violated && state_(r, u) == Consistent) rc = last = r;
      gap = !bounded && c.base < 0 && last - r > kGapRows;
    }
    if (rc < 0 || (violated && bounded)) continue;
    if (bounded && rc > a + kMargin) continue;  // its top boundary is not consistent
    if (standingParallax(u, rc, b) < s.minParallax_px) continue;
    int from = bounded || (c.base >= 0 && !violated) ? hi : std::max(rc, a);
    // Evidence at the top of a stretch open above says that row is on the
    // plane, or on a face standing so little below it that it barely moved: an
    // obstacle whose base is there. The rows down to where such a face would
    // have moved it by a resolvable kResolvablePx stay as appearance has them.
    if (from == rc)
      while (from < b && standingParallax(u, rc, from) < kResolvablePx) ++from;
    mark(demote_, from, b);
  }
}

// Raised points per column (a few structured violating pixels, nearest
// first), kept where a neighbouring column (within 2) has one whose contact
// agrees (the same object); isolated ones are mismatches.
std::vector<FloorVerifier::Column> FloorVerifier::raisedColumns(const Settings& s, VerifyStats& st) {
  const cv::Size ws = state_.size();
  std::vector<Column> cols(ws.width);
  std::vector<std::pair<int, int>> pts;  // (row of the point, row of its floor contact)
  for (int u = 0; u < ws.width; ++u) {
    Column& c = cols[u];
    pts.clear();
    int tried = 0;
    for (int v = ws.height - 3; v >= rangeTop_[u] && tried < kMaxPointsPerColumn; --v) {
      if (!support_(v, u) || grad_(v, u) < s.minGradient) continue;
      ++tried;
      cv::Point3d pt;
      cv::Point2d base;
      if (!measurePoint(s, u, v, pt, base)) continue;
      ++st.matched;
      if (pt.z < s.minHeight_m) continue;
      pts.emplace_back(v, std::clamp(static_cast<int>(std::lround(base.y)), v, ws.height - 1));
      v -= 2;  // the next point a few rows up
    }
    c.raised = static_cast<int>(pts.size());
    for (const auto& [v, br] : pts)
      if (br > c.base) c.base = br;
    // The object of the nearest contact: its points stand on (about) the same row.
    c.pointRow = c.base;
    for (const auto& [v, br] : pts)
      if (br >= c.base - std::max(3, c.base / 20)) c.pointRow = std::min(c.pointRow, v);
  }
  std::vector<Column> kept(ws.width);
  for (int u = 0; u < ws.width; ++u) {
    const Column& c = cols[u];
    st.raisedPoints += c.raised;
    if (c.raised == 0) continue;
    const int tol = std::max(3, c.base / 20);
    bool corroborated = false;
    for (int k = std::max(0, u - 2); k <= std::min(ws.width - 1, u + 2) && !corroborated; ++k)
      corroborated = k != u && cols[k].raised > 0 && std::abs(cols[k].base - c.base) <= tol;
    if (corroborated) kept[u] = c;
  }
  return kept;
}

// The working-pixel promotions and demotions onto the camera-pixel mask.
void FloorVerifier::applyChanges(cv::Mat1b& mask, VerifyStats& st) {
  tmp_.create(state_.size(), CV_8U);
  tmp_.setTo(0);
  tmp_.setTo(1, demote_);
  tmp_.setTo(2, promote_);
  const cv::Rect changed = cv::boundingRect(tmp_);
  if (changed.empty()) return;
  // Only the camera pixels that see a change are mapped and visited.
  const cv::Rect cr = pair_.maps().toCamera(tmp_, changeCam_, cv::INTER_NEAREST, changed);
  for (int v = cr.y; v < cr.y + cr.height; ++v) {
    const uchar* ch = changeCam_.ptr<uchar>(v);
    uchar* m = mask.ptr<uchar>(v);
    for (int u = cr.x; u < cr.x + cr.width; ++u) {
      if (ch[u] == 2 && !m[u]) {
        m[u] = 255;
        ++st.promotedPx;
      } else if (ch[u] == 1 && m[u]) {
        m[u] = 0;
        ++st.demotedPx;
      }
    }
  }
}

// The refined reference pose must stay within what odometry errs over one
// pair: a larger correction aligned the image to something else than the
// floor, so the odometry homography (the pair's own) stands.
void FloorVerifier::rejectImplausibleRefinement(const ParamValues& p) {
  const Pose2D& odo = pair_.reference(last_).pose;
  const double shift = std::hypot(last_.refPose.x_m - odo.x_m, last_.refPose.y_m - odo.y_m);
  const double turn = std::abs(std::remainder(last_.refPose.theta_rad - odo.theta_rad, 2 * M_PI)) * 180 / M_PI;
  if (shift <= p.get(kRefineMaxShiftM) && turn <= p.get(kRefineMaxTurnDeg)) return;
  last_.H = last_.odometryH;
  last_.refPose = odo;
  last_.refined = false;
}

VerifyStats FloorVerifier::apply(const DetectorInput& in, cv::Mat1b& mask) {
  const ParamValues& p = *in.params;
  VerifyStats st;
  Settings s;
  s.scale = workingScale(mask.cols, p.get(kWorkingWidthPx));
  last_ = pair_.prepare(in, PairParams::read(p, "geometry"), RefineParams::read(p, "geometry"), s.scale, false);
  if (last_.status == PairStatus::Ok && last_.refined) rejectImplausibleRefinement(p);
  st.status = last_.status;
  st.pair = last_;
  if (last_.status != PairStatus::Ok || !in.ground) {
    pair_.commit();
    return st;
  }
  s.cam = &in.ground->camera();
  s.minGradient = static_cast<float>(p.get(kMinGradient));
  s.consistentPx = static_cast<float>(p.get(kConsistentPx));
  s.violationPx = static_cast<float>(p.get(kViolationPx));
  s.minResidual = static_cast<float>(p.get(kMinResidual));
  s.minHeight_m = p.get(kMinHeightM);
  s.minParallax_px = p.get(kMinParallaxPx) * pair_.maps().scale();
  s.search = p.get(kSearchPx);
  s.maxRange_m = p.get(kMaxRangeM);
  updateGeometry(*s.cam, s.maxRange_m);
  classifyPixels(s);
  pair_.maps().toWorking(mask, tmp_);
  cv::compare(tmp_, 127, maskW_, cv::CMP_GT);
  std::vector<Column> kept = raisedColumns(s, st);
  promote_.create(state_.size());
  promote_.setTo(0);
  demote_.create(state_.size());
  demote_.setTo(0);
  for (int u = 0; u < state_.cols; ++u) verifyColumn(s, u, kept[u]);
  st.consistentPx = cv::countNonZero(state_ == Consistent);
  st.violatingPx = cv::countNonZero(support_);
  applyChanges(mask, st);
  st.ran = true;
  pair_.commit();
  return st;
}

}  // namespace sightline::two_frame
