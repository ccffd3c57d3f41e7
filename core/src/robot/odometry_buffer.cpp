#include "sightline/robot/odometry_buffer.hpp"

#include <algorithm>
#include <cmath>

namespace sightline::robot {

bool OdometryBuffer::push(const Odometry& o) {
  if (!std::isfinite(o.t_s) || !std::isfinite(o.pose.x_m) || !std::isfinite(o.pose.y_m) ||
      !std::isfinite(o.pose.theta_rad))
    return false;
  std::lock_guard lk(m_);
  if (!d_.empty() && o.t_s <= d_.back().t_s) return false;
  d_.push_back(o);
  while (d_.size() > cap_) d_.pop_front();
  return true;
}

namespace {
Odometry extrapolate(const Odometry& o, double t_s) {
  // Constant-twist motion over a short interval.
  const double dt = t_s - o.t_s;
  Odometry r = o;
  r.t_s = t_s;
  const double th = o.pose.theta_rad + o.twist.w_radps * dt / 2.0;
  r.pose.x_m += o.twist.v_mps * dt * std::cos(th);
  r.pose.y_m += o.twist.v_mps * dt * std::sin(th);
  r.pose.theta_rad = wrapAngle(o.pose.theta_rad + o.twist.w_radps * dt);
  return r;
}
}  // namespace

std::optional<Odometry> OdometryBuffer::at(double t_s) const {
  std::lock_guard lk(m_);
  if (d_.empty() || !std::isfinite(t_s)) return std::nullopt;
  if (t_s <= d_.front().t_s) {
    if (d_.front().t_s - t_s > maxExtra_) return std::nullopt;
    return extrapolate(d_.front(), t_s);
  }
  if (t_s >= d_.back().t_s) {
    if (t_s - d_.back().t_s > maxExtra_) return std::nullopt;
    return extrapolate(d_.back(), t_s);
  }
  const auto hi = std::lower_bound(d_.begin(), d_.end(), t_s, [](const Odometry& o, double t) { return o.t_s < t; });
  const auto lo = hi - 1;
  const double a = (t_s - lo->t_s) / (hi->t_s - lo->t_s);
  Odometry r;
  r.t_s = t_s;
  r.pose.x_m = lo->pose.x_m + a * (hi->pose.x_m - lo->pose.x_m);
  r.pose.y_m = lo->pose.y_m + a * (hi->pose.y_m - lo->pose.y_m);
  r.pose.theta_rad = wrapAngle(lo->pose.theta_rad + a * wrapAngle(hi->pose.theta_rad - lo->pose.theta_rad));
  r.twist.v_mps = lo->twist.v_mps + a * (hi->twist.v_mps - lo->twist.v_mps);
  r.twist.w_radps = lo->twist.w_radps + a * (hi->twist.w_radps - lo->twist.w_radps);
  return r;
}

std::size_t OdometryBuffer::size() const {
  std::lock_guard lk(m_);
  return d_.size();
}
void OdometryBuffer::clear() {
  std::lock_guard lk(m_);
  d_.clear();
}

}  // namespace sightline::robot
