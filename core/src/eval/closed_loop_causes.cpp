// Why a closed-loop run collided (issue 10: "every collision in the report with
// its cause"), from the simulator's ground truth and what the robot's camera
// could see and its map held. Evaluation only: perception and control never
// read any of this.
#include <algorithm>
#include <cmath>

#include "sightline/eval/closed_loop.hpp"

namespace sightline::eval {
namespace {

Eigen::Vector2d nearestOnSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

// Nearest point of the static world to p, with what it belongs to.
Eigen::Vector2d nearestStatic(const sim::World& w, const Eigen::Vector2d& p, std::string& what, double& dist,
                              double& height) {
  Eigen::Vector2d best = p;
  dist = 1e9;
  auto take = [&](const Eigen::Vector2d& q, const char* kind, double h) {
    if (const double d = (q - p).norm(); d < dist) {
      dist = d;
      best = q;
      what = kind;
      height = h;
    }
  };
  for (const auto& x : w.walls) take(nearestOnSegment(p, x.a, x.b), "wall", x.height_m);
  for (const auto& b : w.boxes) {
    const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
    const Eigen::Vector2d q = p - b.centre;
    const double lx = std::clamp(c * q.x() + s * q.y(), -0.5 * b.sx_m, 0.5 * b.sx_m);
    const double ly = std::clamp(-s * q.x() + c * q.y(), -0.5 * b.sy_m, 0.5 * b.sy_m);
    take(b.centre + Eigen::Vector2d(c * lx - s * ly, s * lx + c * ly), "box", b.sz_m);
  }
  auto onCircle = [&](const Eigen::Vector2d& centre, double r) {
    const Eigen::Vector2d d = p - centre;
    return d.norm() > 1e-9 ? Eigen::Vector2d(centre + r * d.normalized()) : centre;
  };
  for (const auto& c : w.cylinders) take(onCircle(c.centre, c.radius_m), "cylinder", c.height_m);
  for (const auto& b : w.balls) take(onCircle(b.centre, b.radius_m), "ball", 2 * b.radius_m);
  return best;
}

Eigen::Vector2d toRobot(const Pose2D& pose, const Eigen::Vector2d& w) {
  const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
  const Eigen::Vector2d d = w - Eigen::Vector2d(pose.x_m, pose.y_m);
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

}  // namespace

double ClosedLoopRecorder::clearanceAt(double x_m, double y_m) const {
  double d = footprintClearance_m(world_, x_m, y_m, radius_m_);
  if (moverDistance_) d = std::min(d, moverDistance_(x_m, y_m) - radius_m_);
  return d;
}

CollisionCause ClosedLoopRecorder::classify(std::size_t event, const CollisionProbe& probe) const {
  CollisionCause c;
  c.t_s = collisionTimes_[event];
  c.robot = collisionAt_[event];
  double dist = 0, height = 0.05;
  c.hit = nearestStatic(world_, c.robot, c.obstacle, dist, height);
  if (moverDistance_ && moverDistance_(c.robot.x(), c.robot.y()) < dist) {
    // A mover is nearer: the hit point is on the robot's rim towards it (its shape is not known here).
    c.obstacle = "mover";
    Pose2D at;
    for (auto it = samples_.rbegin(); it != samples_.rend(); ++it)
      if (it->t_s <= c.t_s + 1e-9) {
        at = it->pose;
        break;
      }
    c.hit = c.robot + radius_m_ * Eigen::Vector2d(std::cos(at.theta_rad), std::sin(at.theta_rad));
    height = 0.1;  // whatever its shape, something of a leg's or a ball's height
  }
  // In view from any pose of the window before the event: the hit point at the
  // floor or up the obstacle's face (a wall whose foot is in the blind zone
  // below the image still shows its face).
  for (auto it = samples_.rbegin(); it != samples_.rend() && probe.inView; ++it) {
    if (it->t_s > c.t_s + 1e-9) continue;
    if (it->t_s < c.t_s - probe.view_window_s) break;
    const Eigen::Vector2d r = toRobot(it->pose, c.hit);
    for (double z : {0.0, 0.25 * height, 0.5 * height, height})
      if (probe.inView(r.x(), r.y(), z)) c.inView = true;
    if (c.inView) break;
  }
  if (probe.inMap && !samples_.empty()) {
    const Eigen::Vector2d r = toRobot(samples_.back().pose, c.hit);
    c.inMap = probe.inMap(r.x(), r.y());
  }
  c.cause = c.inMap ? "planner" : c.inView ? "perception miss" : "out of view";
  return c;
}

void ClosedLoopRecorder::classifyCollisions(const CollisionProbe& probe) {
  while (causes_.size() < collisionTimes_.size()) causes_.push_back(classify(causes_.size(), probe));
}

}  // namespace sightline::eval
