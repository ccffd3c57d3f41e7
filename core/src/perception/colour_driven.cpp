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
                               float maxD) {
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
  for (Colour& c : confirmed_)
    if (drivenColourDistance(now.mean, c.mean, c.var) <= maxD) {
      c.seenAt_m = odometer_m_;  // a known floor colour (not yet applied to this evidence)
      return;
    }
  missing_m_ = 0;
  if (candidate_ && drivenColourDistance(now.mean, candidate_->mean, candidate_->var) <= maxD) {
    travel_m_ += forward;
    for (int k = 0; k < 3; ++k) {  // follow it slowly (the light changes along the way)
      candidate_->mean[k] += 0.1f * (now.mean[k] - candidate_->mean[k]);
      candidate_->var[k] = std::max(candidate_->var[k], now.var[k]);
    }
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

void DrivenOverColours::apply(const cv::Mat& bgr, const GroundModel* ground, float lo, float inv,
                              cv::Mat1f& evidence) {
  if (confirmed_.empty() || !ground || ground->width() != bgr.cols || ground->height() != bgr.rows) return;
  prepareScale(*ground);
  const int W = bgr.cols, H = bgr.rows, nc = static_cast<int>(confirmed_.size()), nw = (W + 63) / 64;
  // Eq. 5.1's tables per confirmed colour with the ramp folded in, as the main
  // model's: clamp((D - lo) * inv) = clamp(sum of the scaled entries).
  float lut[kMaxColours][3][256];
  for (int k = 0; k < nc; ++k) {
    fillLut(lut[k], confirmed_[k].mean, confirmed_[k].var, ColourFloorModel::Space::RGB);
    if (inv != 0.0f)
      for (int c = 0; c < 3; ++c)
        for (float& x : lut[k][c]) x = x * inv - (c == 0 ? lo * inv : 0.0f);
  }
  // One pass down the floor rows. `lowered_` holds the evidence the confirmed
  // colours give; a candidate is an obstacle pixel (>= 0.5) they lower below
  // 0.5, kept as bits per row. Only thin runs of candidates (at most
  // kLineWidth_m across the floor, along the row or down the column) are floor
  // pattern; a box or a wall of that colour stays obstacle. Row runs are
  // lowered at once; a column's run is lowered when it closes, its length from
  // the rows' running sum of metres, so the work follows the runs, not the pixels.
  if (lowered_.size() != bgr.size()) lowered_ = cv::Mat1f(bgr.size(), 1.0f);  // pixels not written keep a value
  rowBuf_.resize(static_cast<size_t>(W));
  bits_.assign(static_cast<size_t>(2 * nw), 0);
  colStart_.assign(static_cast<size_t>(W), -1);
  const bool avx2 = lutSumUsesAvx2();
  for (int v = 0; v <= H; ++v) {
    std::uint64_t* cur = bits_.data() + (v & 1) * nw;
    const std::uint64_t* above = bits_.data() + ((v + 1) & 1) * nw;
    std::fill(cur, cur + nw, std::uint64_t(0));
    if (v < H && across_[static_cast<size_t>(v)] > 0) {
      const uchar* q = bgr.ptr<uchar>(v);
      float* e = evidence.ptr<float>(v);
      float* l = lowered_.ptr<float>(v);
      if (inv == 0.0f) {  // hard step
        for (int u = 0; u < W; ++u, q += 3) {
          float D = lut[0][0][q[0]] + lut[0][1][q[1]] + lut[0][2][q[2]];
          for (int k = 1; k < nc; ++k) D = std::min(D, lut[k][0][q[0]] + lut[k][1][q[1]] + lut[k][2][q[2]]);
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
      int u = 0;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
      if (avx2) u = candidateBitsAvx2(e, l, W, cur);
#endif
      for (; u < W; ++u) cur[u >> 6] |= static_cast<std::uint64_t>(e[u] >= 0.5f && l[u] < 0.5f) << (u & 63);
      // Runs along the row.
      const float across = across_[static_cast<size_t>(v)];
      for (u = nextBit(cur, 0, W, true); u < W; u = nextBit(cur, u, W, true)) {
        const int end = nextBit(cur, u, W, false);
        if ((end - u) * across <= kLineWidth_m)
          for (int x = u; x < end; ++x) e[x] = std::min(e[x], l[x]);
        u = end;
      }
    }
    // Runs down the columns: opened where this row has a candidate and the
    // row above none, closed the other way round (row H closes every run).
    for (int w = 0; w < nw; ++w) {
      std::uint64_t opened = cur[w] & ~above[w], closed = above[w] & ~cur[w];
      for (; closed; closed &= closed - 1) {
        const int u = 64 * w + std::countr_zero(closed);
        const int start = colStart_[static_cast<size_t>(u)];
        if (downSum_[static_cast<size_t>(v)] - downSum_[static_cast<size_t>(start)] <= kLineWidth_m)
          for (int r = start; r < v; ++r) evidence(r, u) = std::min(evidence(r, u), lowered_(r, u));
      }
      for (; opened; opened &= opened - 1) colStart_[static_cast<size_t>(64 * w + std::countr_zero(opened))] = v;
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
  if (learn) driven_->update(src8, region_, regionBox_, out.map, in.odomPose, driveM, maxD);
  driven_->apply(src8, in.ground, lo, inv, out.map);
  out.diagnostics["driven_over_colours"] = static_cast<double>(driven_->confirmed().size());
  out.diagnostics["driven_over_candidate_m"] = driven_->candidateTravel_m();
}

}  // namespace sightline
