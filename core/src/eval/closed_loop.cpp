#include "sightline/eval/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

namespace sightline::eval {
namespace {

double pointSegment_m(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Bounding box of every obstacle of the world (the start pose included).
void worldBounds(const sim::World& w, const Pose2D& start, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  lo = hi = Eigen::Vector2d(start.x_m, start.y_m);
  auto grow = [&](const Eigen::Vector2d& p, double r) {
    lo = lo.cwiseMin(p - Eigen::Vector2d(r, r));
    hi = hi.cwiseMax(p + Eigen::Vector2d(r, r));
  };
  for (const auto& x : w.walls) {
    grow(x.a, 0);
    grow(x.b, 0);
  }
  for (const auto& b : w.boxes) grow(b.centre, 0.5 * std::hypot(b.sx_m, b.sy_m));
  for (const auto& c : w.cylinders) grow(c.centre, c.radius_m);
  for (const auto& b : w.balls) grow(b.centre, b.radius_m);
  if ((hi - lo).minCoeff() < 0.5) grow(Eigen::Vector2d(start.x_m, start.y_m), 2.0);  // an open world
}

}  // namespace

double footprintClearance_m(const sim::World& world, double x_m, double y_m, double radius_m) {
  const Eigen::Vector2d p(x_m, y_m);
  double d = 1e9;
  for (const auto& w : world.walls) d = std::min(d, pointSegment_m(p, w.a, w.b));
  for (const auto& b : world.boxes) {
    // Distance to the rotated rectangle (0 inside).
    const Eigen::Vector2d q = p - b.centre;
    const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
    const double lx = c * q.x() + s * q.y(), ly = -s * q.x() + c * q.y();
    d = std::min(d, std::hypot(std::max(std::abs(lx) - 0.5 * b.sx_m, 0.0), std::max(std::abs(ly) - 0.5 * b.sy_m, 0.0)));
  }
  for (const auto& c : world.cylinders) d = std::min(d, (p - c.centre).norm() - c.radius_m);
  for (const auto& b : world.balls) d = std::min(d, (p - b.centre).norm() - b.radius_m);
  return d - radius_m;
}

ClosedLoopRecorder::ClosedLoopRecorder(const sim::World& world, double robotRadius_m, const Pose2D& start,
                                       ClosedLoopConfig cfg)
    : world_(world), radius_m_(robotRadius_m), cfg_(cfg) {
  Eigen::Vector2d lo, hi;
  worldBounds(world, start, lo, hi);
  minX_ = lo.x();
  minY_ = lo.y();
  cols_ = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cfg_.cell_m)));
  rows_ = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cfg_.cell_m)));
  cellReachable_.assign(static_cast<size_t>(cols_) * rows_, 0);
  cellVisited_.assign(cellReachable_.size(), 0);
  floodReachable(start);
}

int ClosedLoopRecorder::cellIndex(double x_m, double y_m) const {
  const int c = static_cast<int>(std::floor((x_m - minX_) / cfg_.cell_m));
  const int r = static_cast<int>(std::floor((y_m - minY_) / cfg_.cell_m));
  if (c < 0 || r < 0 || c >= cols_ || r >= rows_) return -1;
  return r * cols_ + c;
}

void ClosedLoopRecorder::floodReachable(const Pose2D& start) {
  auto fits = [&](int i) {
    const double x = minX_ + (i % cols_ + 0.5) * cfg_.cell_m, y = minY_ + (i / cols_ + 0.5) * cfg_.cell_m;
    return footprintClearance_m(world_, x, y, radius_m_) >= 0;
  };
  std::vector<std::uint8_t> seen(cellReachable_.size(), 0);
  std::deque<int> open;
  const int s = cellIndex(start.x_m, start.y_m);
  if (s < 0) return;
  // The start cell counts even when its centre is too near an obstacle for the footprint.
  seen[s] = 1;
  open.push_back(s);
  while (!open.empty()) {
    const int i = open.front();
    open.pop_front();
    cellReachable_[i] = 1;
    ++reachable_;
    const int c = i % cols_, r = i / cols_;
    const int nb[4][2] = {{c + 1, r}, {c - 1, r}, {c, r + 1}, {c, r - 1}};
    for (const auto& n : nb) {
      if (n[0] < 0 || n[1] < 0 || n[0] >= cols_ || n[1] >= rows_) continue;
      const int j = n[1] * cols_ + n[0];
      if (seen[j]) continue;
      seen[j] = 1;
      if (fits(j)) open.push_back(j);
    }
  }
}

std::uint8_t ClosedLoopRecorder::nameIndex(const std::string& name) {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return static_cast<std::uint8_t>(i);
  if (names_.size() == 255) return 254;  // cannot happen (3 modes, a few planners): the last name stands in
  names_.push_back(name);
  return static_cast<std::uint8_t>(names_.size() - 1);
}

void ClosedLoopRecorder::record(double t_s, const Pose2D& pose, const Twist& commanded, bool simCollision,
                                const std::string& mode, const std::string& planner) {
  TrajectorySample s;
  s.t_s = t_s;
  s.pose = pose;
  s.commanded = commanded;
  s.mode = nameIndex(mode);
  s.planner = nameIndex(planner);
  const double clearance = std::max(0.0, clearanceAt(pose.x_m, pose.y_m));
  minClearance_m_ = std::min(minClearance_m_, clearance);
  s.contact = simCollision || clearance <= cfg_.contact_m;
  if (!samples_.empty()) {
    const TrajectorySample& p = samples_.back();
    const double dt = t_s - p.t_s;
    const double ds = std::hypot(pose.x_m - p.pose.x_m, pose.y_m - p.pose.y_m);
    const double dth = std::remainder(pose.theta_rad - p.pose.theta_rad, 2 * M_PI);
    if (dt > 0) {
      // Signed forward speed: the displacement projected on the heading.
      const double fwd = (pose.x_m - p.pose.x_m) * std::cos(p.pose.theta_rad) + (pose.y_m - p.pose.y_m) * std::sin(p.pose.theta_rad);
      s.velocity = {fwd / dt, dth / dt};
      maxSpeed_ = std::max(maxSpeed_, ds / dt);
      if (p.contact) contact_s_ += dt;
      const bool commandedMotion = std::abs(p.commanded.v_mps) > 0.02 || std::abs(p.commanded.w_radps) > 0.1;
      const bool moved = ds / dt >= 0.01 || std::abs(dth) / dt >= 0.02;
      if (commandedMotion && (!moved || s.contact)) stuck_s_ += dt;
    }
    distance_m_ += ds;
  }
  if (clearance >= cfg_.separation_m) separated_ = true;
  if (s.contact && !inContact_ && separated_) {
    collisionTimes_.push_back(t_s);
    collisionAt_.emplace_back(pose.x_m, pose.y_m);
    separated_ = false;
  }
  inContact_ = s.contact;
  if (const int i = cellIndex(pose.x_m, pose.y_m); i >= 0) cellVisited_[i] = 1;
  samples_.push_back(std::move(s));
}

ClosedLoopSummary ClosedLoopRecorder::summary(double wall_s) const {
  ClosedLoopSummary out;
  const double T = samples_.size() >= 2 ? samples_.back().t_s - samples_.front().t_s : 0.0;
  out.sim_minutes = T / 60.0;
  out.collisions = static_cast<int>(collisionTimes_.size());
  if (!collisionTimes_.empty()) out.first_collision_s = collisionTimes_.front();
  out.contact_s = contact_s_;
  out.distance_m = distance_m_;
  out.mean_speed_mps = T > 0 ? distance_m_ / T : 0.0;
  out.max_speed_mps = maxSpeed_;
  out.min_clearance_m = samples_.empty() ? 0.0 : minClearance_m_;
  out.stuck_s = stuck_s_;
  int visited = 0;
  for (size_t i = 0; i < cellVisited_.size(); ++i) visited += (cellVisited_[i] && cellReachable_[i]) ? 1 : 0;
  out.coverage_fraction = reachable_ > 0 ? static_cast<double>(visited) / reachable_ : 0.0;
  out.wall_s = wall_s;
  out.causes = causes_;
  return out;
}

}  // namespace sightline::eval
