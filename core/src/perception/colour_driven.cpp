// Floor colours the robot has driven over (see colour_driven.hpp).
#include "colour_driven.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "colour_stats.hpp"
#include "sightline/perception/detectors.hpp"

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
// the ground model; 0 for rows that do not see the floor there.
void DrivenOverColours::prepareScale(const GroundModel& g) {
  if (scaleFor_ == cv::Size(g.width(), g.height())) return;
  scaleFor_ = cv::Size(g.width(), g.height());
  const int uc = std::clamp(g.width() / 2, 0, g.width() - 2);
  across_.assign(g.height(), 0.0f);
  down_.assign(g.height(), 0.0f);
  for (int v = 1; v < g.height(); ++v) {
    if (!g.seesFloor(uc, v) || !g.seesFloor(uc + 1, v) || !g.seesFloor(uc, v - 1)) continue;
    const FloorPoint a = g.floorAtPixel(uc, v), b = g.floorAtPixel(uc + 1, v), c = g.floorAtPixel(uc, v - 1);
    across_[v] = static_cast<float>(std::hypot(b.x_m - a.x_m, b.y_m - a.y_m));
    down_[v] = static_cast<float>(std::hypot(c.x_m - a.x_m, c.y_m - a.y_m));
  }
}

void DrivenOverColours::apply(const cv::Mat& bgr, const GroundModel* ground, float lo, float inv,
                              cv::Mat1f& evidence) {
  if (confirmed_.empty() || !ground || ground->width() != bgr.cols || ground->height() != bgr.rows) return;
  prepareScale(*ground);
  const int W = bgr.cols, H = bgr.rows, nc = static_cast<int>(confirmed_.size());
  float lut[kMaxColours][3][256];
  for (int k = 0; k < nc; ++k) fillLut(lut[k], confirmed_[k].mean, confirmed_[k].var, ColourFloorModel::Space::RGB);
  // The obstacle pixels of a confirmed colour, on the rows that see the floor
  // (`lowered_` holds the evidence that colour gives them). Only thin runs of
  // them (at most kLineWidth_m across the floor, along the row or down the
  // column) are floor pattern; a box or a wall of that colour stays obstacle.
  lowered_.create(bgr.size());
  cand_.create(H + 1, W);  // a last row of zeros closes the columns' runs
  cand_.row(H).setTo(0);
  thin_.create(bgr.size());
  thin_.setTo(0);
  for (int v = 0; v < H; ++v) {
    uchar* c = cand_.ptr<uchar>(v);
    if (!(across_[static_cast<size_t>(v)] > 0)) {
      std::fill(c, c + W, uchar(0));
      continue;
    }
    const uchar* q = bgr.ptr<uchar>(v);
    const float* e = evidence.ptr<float>(v);
    float* l = lowered_.ptr<float>(v);
    for (int u = 0; u < W; ++u) {
      c[u] = 0;
      if (e[u] < 0.5f) continue;
      const uchar* px = q + 3 * u;
      float D = lut[0][0][px[0]] + lut[0][1][px[1]] + lut[0][2][px[2]];
      for (int k = 1; k < nc; ++k) D = std::min(D, lut[k][0][px[0]] + lut[k][1][px[1]] + lut[k][2][px[2]]);
      l[u] = inv == 0.0f ? (D > lo ? 1.0f : 0.0f) : std::clamp((D - lo) * inv, 0.0f, 1.0f);
      c[u] = l[u] < 0.5f ? 255 : 0;
    }
    // Runs along the row.
    const float across = across_[static_cast<size_t>(v)];
    uchar* t = thin_.ptr<uchar>(v);
    for (int u = 0; u < W;) {
      if (!c[u]) {
        ++u;
        continue;
      }
      int e2 = u;
      while (e2 < W && c[e2]) ++e2;
      if ((e2 - u) * across <= kLineWidth_m) std::fill(t + u, t + e2, uchar(255));
      u = e2;
    }
  }
  // Runs down the columns: a run opens and closes only where a row differs
  // from the one above, so rows are compared eight bytes at a time.
  colStart_.assign(static_cast<size_t>(W), -1);
  colMetres_.assign(static_cast<size_t>(W), 0.0);
  for (int v = 0; v <= H; ++v) {
    const uchar* c = cand_.ptr<uchar>(v);
    const uchar* above = v > 0 ? cand_.ptr<uchar>(v - 1) : nullptr;
    const double down = v < H && down_[static_cast<size_t>(v)] > 0 ? down_[static_cast<size_t>(v)] : 1e9;
    for (int u0 = 0; u0 < W; u0 += 8) {
      const int n = std::min(8, W - u0);
      std::uint64_t a = 0, b = 0, d;
      std::memcpy(&a, c + u0, static_cast<size_t>(n));
      if (above) std::memcpy(&b, above + u0, static_cast<size_t>(n));
      d = a | b;
      if (!d) continue;  // no run here, none open
      for (int u = u0; u < u0 + n; ++u) {
        int& start = colStart_[static_cast<size_t>(u)];
        if (c[u]) {
          if (start < 0) start = v, colMetres_[static_cast<size_t>(u)] = 0;
          colMetres_[static_cast<size_t>(u)] += down;
        } else if (start >= 0) {
          if (colMetres_[static_cast<size_t>(u)] <= kLineWidth_m)
            for (int r = start; r < v; ++r) thin_(r, u) = 255;
          start = -1;
        }
      }
    }
  }
  for (int v = 0; v < H; ++v) {
    if (!(across_[static_cast<size_t>(v)] > 0)) continue;
    const uchar* t = thin_.ptr<uchar>(v);
    const float* l = lowered_.ptr<float>(v);
    float* e = evidence.ptr<float>(v);
    for (int u = 0; u < W; ++u)
      if (t[u]) e[u] = std::min(e[u], l[u]);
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
