// Floor colours the robot has driven over (see colour_driven.hpp).
#include "colour_driven.hpp"

#include <algorithm>
#include <cmath>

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
  // The evidence a confirmed colour gives each pixel (the least over the colours).
  lowered_.create(bgr.size());
  lowered_.setTo(1.0f);
  for (const Colour& c : confirmed_) {
    float lut[3][256];
    fillLut(lut, c.mean, c.var, ColourFloorModel::Space::RGB);
    for (int v = 0; v < bgr.rows; ++v) {
      const uchar* q = bgr.ptr<uchar>(v);
      float* l = lowered_.ptr<float>(v);
      for (int u = 0; u < bgr.cols; ++u, q += 3) {
        const float D = lut[0][q[0]] + lut[1][q[1]] + lut[2][q[2]];
        l[u] = std::min(l[u], inv == 0.0f ? (D > lo ? 1.0f : 0.0f) : std::clamp((D - lo) * inv, 0.0f, 1.0f));
      }
    }
  }
  // Only thin lines of it are floor (grout, a pattern's stripes, dots): a run of
  // obstacle pixels of that colour at most kLineWidth_m across the floor, along
  // the row or down the column. A box or a wall of that colour stays obstacle.
  thin_.create(bgr.size());
  thin_.setTo(0);
  auto runs = [&](bool alongRows) {
    const int outer = alongRows ? bgr.rows : bgr.cols, inner = alongRows ? bgr.cols : bgr.rows;
    for (int a = 0; a < outer; ++a) {
      if (alongRows && !(across_[a] > 0)) continue;
      int b = 0;
      while (b < inner) {
        auto at = [&](int k) -> std::pair<int, int> { return alongRows ? std::pair{a, k} : std::pair{k, a}; };
        auto candidate = [&](int k) {
          const auto [v, u] = at(k);
          return evidence(v, u) >= 0.5f && lowered_(v, u) < 0.5f;
        };
        if (!candidate(b)) {
          ++b;
          continue;
        }
        int e = b;
        double metres = 0;
        bool floorAll = true;
        while (e < inner && candidate(e)) {
          const int v = at(e).first;
          const float m = alongRows ? across_[v] : down_[v];
          floorAll &= m > 0;
          metres += m;
          ++e;
        }
        if (floorAll && metres <= kLineWidth_m)
          for (int k = b; k < e; ++k) {
            const auto [v, u] = at(k);
            thin_(v, u) = 255;
          }
        b = e;
      }
    }
  };
  runs(true);
  runs(false);
  for (int v = 0; v < bgr.rows; ++v) {
    const uchar* t = thin_.ptr<uchar>(v);
    const float* l = lowered_.ptr<float>(v);
    float* e = evidence.ptr<float>(v);
    for (int u = 0; u < bgr.cols; ++u)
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
