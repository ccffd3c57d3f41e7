#include "sightline/control/clearance.hpp"

#include <algorithm>
#include <cmath>

namespace sightline {
namespace {
// Curvatures (1/m) of the fan: straight, gentle and tight arcs both ways. Beyond
// the last entry the tightest arc is used (a tighter arc stays nearer the robot).
constexpr double kCurvatures[] = {-8, -5, -3, -2, -1.2, -0.6, -0.25, 0, 0.25, 0.6, 1.2, 2, 3, 5, 8};

double interp(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (xs.empty()) return 0;
  if (x <= xs.front()) return ys.front();
  if (x >= xs.back()) return ys.back();
  const auto it = std::upper_bound(xs.begin(), xs.end(), x);
  const size_t i = static_cast<size_t>(it - xs.begin());
  const double t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
  // The smaller neighbour wins near it: never interpolate a blocked arc open.
  return std::min(ys[i - 1] + t * (ys[i] - ys[i - 1]), t < 0.5 ? ys[i - 1] : ys[i]);
}
}  // namespace

ClearanceEnvelope ClearanceEnvelope::fromWorld(const NavWorld& world, double radius_m, double maxDist_m,
                                               const BrakeRule& rule) {
  ClearanceEnvelope e;
  e.rule = rule;
  if (world.empty()) return e;
  e.valid = true;
  for (double k : kCurvatures) {
    e.curvature_1pm.push_back(k);
    e.forward_m.push_back(world.sweep(Twist{1.0, k}, radius_m, maxDist_m));
    e.backward_m.push_back(world.sweep(Twist{-1.0, -k}, radius_m, maxDist_m));
  }
  e.rotateClear = world.sweep(Twist{0, 1}, radius_m * 0.75, maxDist_m) > 0;
  return e;
}

double ClearanceEnvelope::freeTravel(const Twist& cmd) const {
  if (!valid) return 1e9;
  const double k = cmd.w_radps / cmd.v_mps;  // curvature of the path (sign follows the motion)
  return cmd.v_mps >= 0 ? interp(curvature_1pm, forward_m, k) : interp(curvature_1pm, backward_m, k);
}

double ClearanceEnvelope::maxSpeed(const Twist& cmd) const {
  if (!valid) return 1e9;
  if (std::abs(cmd.v_mps) < 1e-9) return 0;
  const double s = std::max(0.0, freeTravel(cmd) - rule.stop_m);
  // Time to contact >= ttc and stopping distance v^2 / 2a within the free travel.
  return std::min(s / std::max(1e-3, rule.ttc_s), std::sqrt(2 * rule.decel_mps2 * s));
}

Twist ClearanceEnvelope::limit(const Twist& op) const {
  if (!valid) return op;
  Twist out = op;
  if (!rotateClear) out.w_radps = 0;  // something is already inside the footprint: only straight motion
  double v = std::abs(op.v_mps);
  const double sign = op.v_mps < 0 ? -1.0 : 1.0;
  // Lowering v at a kept turn rate tightens the arc; re-check until it fits.
  for (int i = 0; i < 12 && v > 1e-3; ++i) {
    const double vm = maxSpeed(Twist{sign * v, out.w_radps});
    if (v <= vm + 1e-9) break;
    v = std::min(vm, 0.7 * v);
  }
  out.v_mps = v < 0.01 ? 0.0 : sign * v;
  return out;
}

}  // namespace sightline
