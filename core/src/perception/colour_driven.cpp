// Floor colours the robot has driven over (see colour_driven.hpp).
#include "colour_driven.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#endif

#include "colour_stats.hpp"
#include "perception_util.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/perception/lut_sum.hpp"

namespace sightline::detail {
namespace {
float drivenColourDistance(const cv::Vec3f& a, const cv::Vec3f& b, const cv::Vec3f& var) {
  return likeness(a, b, var, ColourFloorModel::Space::RGB);
}
}  // namespace

void DrivenOverColours::reset() {
  confirmed_.clear();
  candidate_.reset();
  travel_m_ = missing_m_ = odometer_m_ = 0;
  last_.reset();
  scaleFor_ = {};  // a new camera or ground model may have the same size
}

void DrivenOverColours::update(const cv::Mat& bgr, const cv::Mat1b& region, const cv::Rect& box,
                               const cv::Mat1f& evidence, const std::optional<Pose2D>& pose, double driveM,
                               float maxD, const GroundModel* ground) {
  // Forward travel since the previous frame (a jump is a glitch or a new run, not travel).
  double forward = 0;
  if (pose && last_) {
    const double dx = pose->x_m - last_->x_m, dy = pose->y_m - last_->y_m;
    const double ds = dx * std::cos(last_->theta_rad) + dy * std::sin(last_->theta_rad);
    if (std::isfinite(ds) && ds > 0 && ds < 0.5) forward = ds;
  }
  last_ = pose;
  odometer_m_ += forward;
  std::erase_if(confirmed_, [&](const Colour& c) { return odometer_m_ - c.seenAt_m > kForget_m; });
  if (!pose || box.area() == 0 || region.size() != evidence.size()) return;

  // The safe-region pixels the main model calls obstacle, and their colour.
  outliers_.create(region.size());
  int inRegion = 0, out = 0;
  for (int v = box.y; v < box.y + box.height; ++v) {
    const uchar* rg = region.ptr<uchar>(v);
    const float* e = evidence.ptr<float>(v);
    uchar* o = outliers_.ptr<uchar>(v);
    for (int u = box.x; u < box.x + box.width; ++u) {
      const bool r = rg[u] != 0, obstacle = r && e[u] >= 0.5f;
      inRegion += r;
      out += obstacle;
      o[u] = obstacle ? 255 : 0;
    }
  }
  const double share = inRegion > 0 ? static_cast<double>(out) / inRegion : 0.0;
  if (share < kMinShare || share > kMaxShare) {
    missing_m_ += forward;
    if (missing_m_ > kMissing_m) candidate_.reset();
    return;
  }
  Colour now;
  int n = 0;
  regionStats8(bgr, outliers_, box, ColourFloorModel::Space::RGB, now.mean, now.var, n);
  if (n == 0) return;
  if (ground && ground->width() == bgr.cols && ground->height() == bgr.rows) {
    prepareScale(*ground);
    now.width_m = measureWidth(box);
  }
  // The stroke width is followed slowly too (a frame may see the pattern at a crossing).
  const auto followWidth = [&](Colour& c) {
    if (now.width_m > 0) c.width_m = c.width_m > 0 ? c.width_m + 0.1 * (now.width_m - c.width_m) : now.width_m;
  };
  for (Colour& c : confirmed_)
    if (drivenColourDistance(now.mean, c.mean, c.var) <= maxD) {
      c.seenAt_m = odometer_m_;  // a known floor colour (not yet applied to this evidence)
      followWidth(c);
      return;
    }
  missing_m_ = 0;
  if (candidate_ && drivenColourDistance(now.mean, candidate_->mean, candidate_->var) <= maxD) {
    travel_m_ += forward;
    for (int k = 0; k < 3; ++k) {  // follow it slowly (the light changes along the way)
      candidate_->mean[k] += 0.1f * (now.mean[k] - candidate_->mean[k]);
      candidate_->var[k] = std::max(candidate_->var[k], now.var[k]);
    }
    followWidth(*candidate_);
  } else {
    candidate_ = now;
    travel_m_ = 0;
  }
  if (driveM > 0 && travel_m_ >= driveM) {
    candidate_->seenAt_m = odometer_m_;
    if (static_cast<int>(confirmed_.size()) >= kMaxColours)
      confirmed_.erase(std::min_element(confirmed_.begin(), confirmed_.end(),
                                        [](const Colour& a, const Colour& b) { return a.seenAt_m < b.seenAt_m; }));
    confirmed_.push_back(*candidate_);
    candidate_.reset();
    travel_m_ = 0;
  }
}

// The median stroke width on the floor of the pattern pixels (outliers_) in
// `box`: per pixel, from its run along the row (r metres) and down the column
// (c metres), 1 / sqrt(1 / r^2 + 1 / c^2), which is a straight line's width at
// any angle to the rows. 0 when the box holds no such pixel on the floor.
double DrivenOverColours::measureWidth(const cv::Rect& box) {
  rowLen_.create(outliers_.size());  // here: each pixel's column run, metres
  for (int u = box.x; u < box.x + box.width; ++u)
    for (int v = box.y; v < box.y + box.height;) {
      if (!outliers_(v, u)) {
        ++v;
        continue;
      }
      int end = v;
      while (end < box.y + box.height && outliers_(end, u)) ++end;
      const float c = static_cast<float>(downSum_[static_cast<size_t>(end)] - downSum_[static_cast<size_t>(v)]);
      for (; v < end; ++v) rowLen_(v, u) = c;
    }
  strokes_.clear();
  for (int v = box.y; v < box.y + box.height; ++v) {
    const float across = across_[static_cast<size_t>(v)];
    if (!(across > 0)) continue;
    const uchar* o = outliers_.ptr<uchar>(v);
    for (int u = box.x; u < box.x + box.width;) {
      if (!o[u]) {
        ++u;
        continue;
      }
      int end = u;
      while (end < box.x + box.width && o[end]) ++end;
      const float r = static_cast<float>(end - u) * across;
      for (; u < end; ++u) {
        const float c = rowLen_(v, u);
        strokes_.push_back(1.0f / std::sqrt(1.0f / (r * r) + 1.0f / (c * c)));
      }
    }
  }
  if (strokes_.empty()) return 0.0;
  auto mid = strokes_.begin() + static_cast<std::ptrdiff_t>(strokes_.size() / 2);
  std::nth_element(strokes_.begin(), mid, strokes_.end());
  return *mid;
}

// Metres per pixel across (u) and down (v) each row at the image centre, from
// the ground model; 0 for rows that do not see the floor there. `downSum_[v]`
// is the metres down the rows above v (a row seeing the floor with no length
// counts 1 m, so no run through it is thin).
void DrivenOverColours::prepareScale(const GroundModel& g) {
  if (scaleFor_ == cv::Size(g.width(), g.height())) return;
  scaleFor_ = cv::Size(g.width(), g.height());
  const int uc = std::clamp(g.width() / 2, 0, g.width() - 2);
  across_.assign(g.height(), 0.0f);
  downSum_.assign(static_cast<size_t>(g.height()) + 1, 0.0);
  for (int v = 0; v < g.height(); ++v) {
    double down = 0;
    if (v > 0 && g.seesFloor(uc, v) && g.seesFloor(uc + 1, v) && g.seesFloor(uc, v - 1)) {
      const FloorPoint a = g.floorAtPixel(uc, v), b = g.floorAtPixel(uc + 1, v), c = g.floorAtPixel(uc, v - 1);
      across_[v] = static_cast<float>(std::hypot(b.x_m - a.x_m, b.y_m - a.y_m));
      down = std::hypot(c.x_m - a.x_m, c.y_m - a.y_m);
      if (!(down > 0)) down = 1.0;
    }
    downSum_[static_cast<size_t>(v) + 1] = downSum_[static_cast<size_t>(v)] + down;
  }
}

namespace {

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// Bits of e >= 0.5 && l < 0.5, eight pixels a step; the first pixel left to do.
__attribute__((target("avx2"))) int candidateBitsAvx2(const float* e, const float* l, int n, std::uint64_t* bits) {
  const __m256 half = _mm256_set1_ps(0.5f);
  int u = 0;
  for (; u + 8 <= n; u += 8) {
    const __m256 c = _mm256_and_ps(_mm256_cmp_ps(_mm256_loadu_ps(e + u), half, _CMP_GE_OQ),
                                   _mm256_cmp_ps(_mm256_loadu_ps(l + u), half, _CMP_LT_OQ));
    bits[u >> 6] |= static_cast<std::uint64_t>(_mm256_movemask_ps(c)) << (u & 63);
  }
  return u;
}
#endif

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// Whether any of e[0..7] is >= 0.5.
__attribute__((target("avx2"))) bool anyObstacle8(const float* e) {
  return _mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(e), _mm256_set1_ps(0.5f), _CMP_GE_OQ)) != 0;
}
#endif

// The first set (want = true) or clear bit at or after `u`, or n.
int nextBit(const std::uint64_t* bits, int u, int n, bool want) {
  while (u < n) {
    std::uint64_t w = bits[u >> 6];
    if (!want) w = ~w;
    w &= ~std::uint64_t(0) << (u & 63);
    if (w) return std::min(n, (u & ~63) + std::countr_zero(w));
    u = (u & ~63) + 64;
  }
  return n;
}

}  // namespace

// Eq. 5.1 of a pixel against the nearest blend of the floor colour m and a
// pattern colour g (a pixel straddling the edge of a grout line sees some of
// each), through the main model's ramp. `bound` is a table lower bound of D
// (each component's distance outside the segment's range) that rejects most
// pixels, walls and boxes, with three lookups.
struct BlendTest {
  cv::Vec3f g, d, w;  // pattern colour, m - g, 1 / (2 v^2 + 1)
  float invDd = 0, lo = 0, inv = 0, reject = 0;
  float bound[3][256];
  BlendTest(const cv::Vec3f& m, const cv::Vec3f& gc, const cv::Vec3f& var, float lo_, float inv_)
      : g(gc), d(m - gc), lo(lo_), inv(inv_) {
    const float dd = d.dot(d);
    invDd = dd > 0 ? 1.0f / dd : 0.0f;
    reject = inv == 0.0f ? lo : lo + 1.0f / inv;  // D above it: evidence 1
    for (int k = 0; k < 3; ++k) {
      w[k] = 1.0f / (2.0f * var[k] * var[k] + 1.0f);
      const float a = std::min(m[k], g[k]), b = std::max(m[k], g[k]);
      for (int i = 0; i < 256; ++i) {
        const float x = i / 255.0f, out = x < a ? a - x : x > b ? x - b : 0.0f;
        bound[k][i] = out * out * w[k];
      }
    }
  }
  float evidence(const uchar* q) const {
    if (bound[0][q[0]] + bound[1][q[1]] + bound[2][q[2]] > reject) return 1.0f;
    const cv::Vec3f pg(q[0] / 255.0f - g[0], q[1] / 255.0f - g[1], q[2] / 255.0f - g[2]);
    const float t = std::clamp(pg.dot(d) * invDd, 0.0f, 1.0f);
    float D = 0;
    for (int k = 0; k < 3; ++k) {
      const float r = pg[k] - t * d[k];
      D += r * r * w[k];
    }
    return ramp(D, lo, inv);
  }
};

// Row v of `lowered_`: the evidence the confirmed colours (and their blends
// with the floor colour, when given) leave where the main model says obstacle.
void DrivenOverColours::loweredRow(const uchar* q, int W, const float (*lut)[3][256], const BlendTests& blends,
                                   float lo, float inv, const float* e, float* l) {
  const int nc = static_cast<int>(confirmed_.size());
  if (inv == 0.0f) {  // hard step
    for (int u = 0; u < W; ++u) {
      const uchar* p = q + 3 * u;
      float D = lut[0][0][p[0]] + lut[0][1][p[1]] + lut[0][2][p[2]];
      for (int k = 1; k < nc; ++k) D = std::min(D, lut[k][0][p[0]] + lut[k][1][p[1]] + lut[k][2][p[2]]);
      l[u] = D > lo ? 1.0f : 0.0f;
    }
  } else {
    // Only where the evidence is obstacle (the other pixels' l is not read).
    clampedLutSum3RowWhere(q, W, lut[0], e, l);
    for (int k = 1; k < nc; ++k) {
      clampedLutSum3RowWhere(q, W, lut[k], e, rowBuf_.data());
      for (int u = 0; u < W; ++u) l[u] = std::min(l[u], rowBuf_[static_cast<size_t>(u)]);
    }
  }
  if (blends.empty()) return;
  [[maybe_unused]] const bool avx2 = lutSumUsesAvx2();
  for (int u = 0; u < W;) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    if (avx2 && u + 8 <= W && !anyObstacle8(e + u)) {  // floor: nothing to do
      u += 8;
      continue;
    }
#endif
    if (e[u] >= 0.5f && l[u] >= 0.5f)
      for (const BlendTest& b : blends) l[u] = std::min(l[u], b.evidence(q + 3 * u));
    ++u;
  }
}

// The widest stroke taken as the pattern, per row (see kWidthFactor).
void DrivenOverColours::prepareLimits(int H) {
  double widest = 0;
  for (const Colour& c : confirmed_) widest = std::max(widest, c.width_m);
  limit_.assign(static_cast<size_t>(H), 1.0 / (kLineWidth_m * kLineWidth_m));
  if (widest > 0)
    for (int v = 0; v < H; ++v) {
      const double px = downSum_[static_cast<size_t>(v) + 1] - downSum_[static_cast<size_t>(v)];
      const double limit = std::min(kLineWidth_m, kWidthFactor * widest + px);
      limit_[static_cast<size_t>(v)] = 1.0 / (limit * limit);
    }
}

// The column run of candidates rows start..end-1 of column u has closed: its
// pixels whose stroke is thin are pattern and take the lowered evidence,
// unless the run is the thin lower face of an obstacle standing above it.
void DrivenOverColours::closeColumnRun(int u, int start, int end, cv::Mat1f& evidence) {
  const double c = downSum_[static_cast<size_t>(end)] - downSum_[static_cast<size_t>(start)];
  if (capped_[static_cast<size_t>(u)] && c <= kLineWidth_m) return;
  // stroke <= limit as 1 / r^2 + 1 / c^2 >= 1 / limit^2 (rowLen_ holds 1 / r^2, limit_ 1 / limit^2).
  const double invC2 = 1.0 / (c * c);
  for (int r = start; r < end; ++r)
    if (rowLen_(r, u) + invC2 >= limit_[static_cast<size_t>(r)])
      evidence(r, u) = std::min(evidence(r, u), lowered_(r, u));
}

void DrivenOverColours::apply(const cv::Mat& bgr, const GroundModel* ground, float lo, float inv,
                              cv::Mat1f& evidence, const cv::Vec3f* floorMean) {
  if (confirmed_.empty() || !ground || ground->width() != bgr.cols || ground->height() != bgr.rows) return;
  prepareScale(*ground);
  const int W = bgr.cols, H = bgr.rows, nw = (W + 63) / 64;
  // Eq. 5.1's tables per confirmed colour with the ramp folded in, as the main
  // model's: clamp((D - lo) * inv) = clamp(sum of the scaled entries).
  float lut[kMaxColours][3][256];
  for (size_t k = 0; k < confirmed_.size(); ++k) {
    fillLut(lut[k], confirmed_[k].mean, confirmed_[k].var, ColourFloorModel::Space::RGB);
    if (inv != 0.0f)
      for (int c = 0; c < 3; ++c)
        for (float& x : lut[k][c]) x = x * inv - (c == 0 ? lo * inv : 0.0f);
  }
  prepareLimits(H);
  BlendTests blends;
  if (floorMean)
    for (const Colour& c : confirmed_) blends.emplace_back(*floorMean, c.mean, c.var, lo, inv);
  // One pass down the floor rows. `lowered_` holds the evidence the confirmed
  // colours give; a candidate is an obstacle pixel (>= 0.5) they lower below
  // 0.5, kept as bits per row. Only thin strokes of candidates are floor
  // pattern; a box or a wall of that colour stays obstacle. Each candidate's
  // row run is noted as its row is read; its column run is decided when it
  // closes, its length from the rows' running sum of metres, so the work
  // follows the runs, not the pixels.
  if (lowered_.size() != bgr.size()) lowered_ = cv::Mat1f(bgr.size(), 1.0f);  // pixels not written keep a value
  rowLen_.create(bgr.size());
  rowBuf_.resize(static_cast<size_t>(W));
  bits_.assign(static_cast<size_t>(2 * nw), 0);
  colStart_.assign(static_cast<size_t>(W), -1);
  capped_.assign(static_cast<size_t>(W), 0);
  const bool avx2 = lutSumUsesAvx2();
  for (int v = 0; v <= H; ++v) {
    std::uint64_t* cur = bits_.data() + (v & 1) * nw;
    const std::uint64_t* above = bits_.data() + ((v + 1) & 1) * nw;
    std::fill(cur, cur + nw, std::uint64_t(0));
    if (v < H && across_[static_cast<size_t>(v)] > 0) {
      const float* e = evidence.ptr<float>(v);
      float* l = lowered_.ptr<float>(v);
      loweredRow(bgr.ptr<uchar>(v), W, lut, blends, lo, inv, e, l);
      int u = 0;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
      if (avx2) u = candidateBitsAvx2(e, l, W, cur);
#endif
      for (; u < W; ++u) cur[u >> 6] |= static_cast<std::uint64_t>(e[u] >= 0.5f && l[u] < 0.5f) << (u & 63);
      const float across = across_[static_cast<size_t>(v)];
      float* len = rowLen_.ptr<float>(v);
      for (u = nextBit(cur, 0, W, true); u < W; u = nextBit(cur, u, W, true)) {
        const int end = nextBit(cur, u, W, false);
        const float r = static_cast<float>(end - u) * across;
        std::fill(len + u, len + end, 1.0f / (r * r));
        u = end;
      }
    }
    // Runs down the columns: opened where this row has a candidate and the
    // row above none, closed the other way round (row H closes every run). A
    // run opening under an obstacle pixel that no floor colour explains is capped.
    for (int w = 0; w < nw; ++w) {
      std::uint64_t opened = cur[w] & ~above[w], closed = above[w] & ~cur[w];
      for (; closed; closed &= closed - 1) {
        const int u = 64 * w + std::countr_zero(closed);
        closeColumnRun(u, colStart_[static_cast<size_t>(u)], v, evidence);
      }
      for (; opened; opened &= opened - 1) {
        const int u = 64 * w + std::countr_zero(opened);
        colStart_[static_cast<size_t>(u)] = v;
        capped_[static_cast<size_t>(u)] = v > 0 && evidence(v - 1, u) >= 0.5f;
      }
    }
  }
}

}  // namespace sightline::detail

namespace sightline {
namespace {
const DoubleParam kColourDrivenOverM{"colour.driven_over_m"};
}

ColourDetector::ColourDetector() : driven_(std::make_unique<detail::DrivenOverColours>()) {}
ColourDetector::~ColourDetector() = default;

void ColourDetector::applyDrivenOver(const DetectorInput& in, const cv::Mat& src8, bool learn, float lo, float inv,
                                     float maxD, Evidence& out) {
  const double driveM = in.params->get(kColourDrivenOverM);
  if (!(driveM > 0)) {
    driven_->reset();
    return;
  }
  if (learn) driven_->update(src8, region_, regionBox_, out.map, in.odomPose, driveM, maxD, in.ground);
  driven_->apply(src8, in.ground, lo, inv, out.map, &model_.mean);
  out.diagnostics["driven_over_colours"] = static_cast<double>(driven_->confirmed().size());
  out.diagnostics["driven_over_candidate_m"] = driven_->candidateTravel_m();
  double width = 0;
  for (const auto& c : driven_->confirmed()) width = std::max(width, c.width_m);
  out.diagnostics["driven_over_width_m"] = width;
}

}  // namespace sightline
