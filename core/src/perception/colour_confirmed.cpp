// The colour detector's confirmed model (colour.confirm_m).
//
// Clarke's run-time adaptation follows the safe region, and the guard
// (colour.guard_fraction) stops it only once a quarter of the region looks
// like obstacle. Approaching a dark object whose shadow and base fill less
// than that, the model drifts toward them a little every frame, until the lit
// floor itself is "obstacle"; then the guard keeps the drifted model, and a
// robot turning on the spot (it sees obstacle all round) never drives again.
//
// Driving gives the check appearance lacks: a safe region that the robot has
// since driven over was floor. So the model of each frame whose region it
// called floor is remembered with the odometer; once the robot has driven
// colour.confirm_m further on about the same heading, that model is confirmed.
// When a kept model calls the region obstacle and the confirmed one calls it
// floor, the confirmed model comes back. An obstacle that fills the region is
// obstacle to both, so it is still held off.
#include <algorithm>
#include <cmath>

#include "colour_stats.hpp"
#include "sightline/perception/detectors.hpp"

namespace sightline {
namespace {
const DoubleParam kColourConfirmM{"colour.confirm_m"};
const DoubleParam kColourGuardFraction{"colour.guard_fraction"};

// A snapshot is taken when the model explains its region this well (its
// fraction called obstacle at most this), once per this much travel, and is
// dropped once the heading has turned this far from the snapshot's.
constexpr double kExplainedFraction = 0.05;
constexpr double kSnapshotStep_m = 0.05;
constexpr double kMaxTurn_rad = 30.0 * M_PI / 180.0;
constexpr size_t kMaxPending = 64;

// The fraction of the region's pixels (inside `box`) whose eq. 5.1 against
// (mean, var) in RGB exceeds t.
double regionFractionBeyond(const cv::Mat& bgr, const cv::Mat1b& region, const cv::Rect& box, const cv::Vec3f& mean,
                            const cv::Vec3f& var, float t) {
  float lut[3][256];
  detail::fillLut(lut, mean, var, ColourFloorModel::Space::RGB);
  long long n = 0, beyond = 0;
  for (int v = box.y; v < box.y + box.height; ++v) {
    const uchar* q = bgr.ptr<uchar>(v) + 3 * box.x;
    const uchar* rg = region.ptr<uchar>(v);
    for (int u = box.x; u < box.x + box.width; ++u, q += 3) {
      if (!rg[u]) continue;
      ++n;
      beyond += lut[0][q[0]] + lut[1][q[1]] + lut[2][q[2]] > t;
    }
  }
  return n > 0 ? static_cast<double>(beyond) / static_cast<double>(n) : 1.0;
}

}  // namespace

void ColourDetector::followConfirmed(const std::optional<Pose2D>& pose, bool candidate, double regionObstacle, float t,
                                     const ParamValues& p, Evidence& out) {
  const double confirm_m = p.get(kColourConfirmM);
  Confirmed& c = confirmed_;
  if (!(confirm_m > 0) || !pose || !std::isfinite(pose->x_m) || !std::isfinite(pose->y_m) ||
      !std::isfinite(pose->theta_rad)) {
    c.pending.clear();
    c.last.reset();
    return;
  }
  if (c.last) {
    const double dx = pose->x_m - c.last->x_m, dy = pose->y_m - c.last->y_m;
    const double forward = dx * std::cos(pose->theta_rad) + dy * std::sin(pose->theta_rad);
    if (std::abs(forward) < 1.0) c.odometer_m += forward;  // a jump is a glitch, not travel
  }
  c.last = *pose;
  // Turned away from a snapshot's region: driving on no longer passes over it.
  std::erase_if(c.pending, [&](const Confirmed::Snapshot& s) {
    return std::abs(std::remainder(pose->theta_rad - s.theta_rad, 2 * M_PI)) > kMaxTurn_rad;
  });
  while (!c.pending.empty() && c.odometer_m >= c.pending.front().odometer_m + confirm_m) {
    c.model = c.pending.front();
    c.pending.pop_front();
  }
  const bool explained = candidate && regionObstacle <= kExplainedFraction;
  if (explained && model_.valid && (c.pending.empty() || c.odometer_m >= c.pending.back().odometer_m + kSnapshotStep_m)) {
    if (c.pending.size() >= kMaxPending) c.pending.pop_front();
    c.pending.push_back({c.odometer_m, pose->theta_rad, model_.mean, model_.variance, t});
  }
  out.diagnostics["confirmed"] = c.model ? 1 : 0;
}

bool ColourDetector::restoreConfirmed(const cv::Mat& src8, double regionObstacle, const ParamValues& p,
                                      Evidence& out) {
  const Confirmed& c = confirmed_;
  if (!c.model || !(p.get(kColourConfirmM) > 0) || regionBox_.area() == 0) return false;
  const double guard = p.get(kColourGuardFraction);
  const double theirs = regionFractionBeyond(src8, region_, regionBox_, c.model->mean, c.model->var, c.model->t);
  out.diagnostics["confirmed_region_obstacle_fraction"] = theirs;
  if (theirs > guard || theirs > 0.5 * regionObstacle) return false;
  model_.mean = c.model->mean;
  model_.variance = c.model->var;
  out.diagnostics["model_restored"] = 1;
  return true;
}

}  // namespace sightline
