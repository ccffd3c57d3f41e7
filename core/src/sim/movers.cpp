#include "sightline/sim/movers.hpp"

#include <algorithm>
#include <cmath>

namespace sightline::sim {
namespace {

double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double len2 = e.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(e) / len2, 0.0, 1.0) : 0.0;
  return (a + t * e - p).norm();
}

double rectDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& c, double hx, double hy, double yaw) {
  const Eigen::Vector2d d = p - c;
  const double cs = std::cos(yaw), sn = std::sin(yaw);
  const double lx = cs * d.x() + sn * d.y(), ly = -sn * d.x() + cs * d.y();
  return std::hypot(std::max(std::abs(lx) - hx, 0.0), std::max(std::abs(ly) - hy, 0.0));
}

Eigen::Vector2d unit(double a) { return {std::cos(a), std::sin(a)}; }

}  // namespace

std::vector<MoverPart> moverParts(const Mover& m, const MoverPose& p) {
  std::vector<MoverPart> out;
  MoverPart part;
  part.centre = p.centre;
  part.height_m = m.height_m;
  switch (m.shape) {
    case MoverShape::Ball:
      part.kind = MoverShape::Ball;
      part.radius_m = m.radius_m;
      part.height_m = 2 * m.radius_m;
      out.push_back(part);
      break;
    case MoverShape::Cylinder:
      part.kind = MoverShape::Cylinder;
      part.radius_m = m.radius_m;
      out.push_back(part);
      break;
    case MoverShape::Box:
      part.kind = MoverShape::Box;
      part.hx_m = 0.5 * m.sx_m, part.hy_m = 0.5 * m.sy_m, part.yaw_rad = p.heading_rad;
      out.push_back(part);
      break;
    case MoverShape::Person: {
      // Two legs across the heading, swinging in opposition along it.
      const Eigen::Vector2d fwd = unit(p.heading_rad), left(-fwd.y(), fwd.x());
      const double swing = 0.5 * m.stride_m * std::sin(p.gait_rad);
      part.kind = MoverShape::Cylinder;
      part.radius_m = m.radius_m;
      for (int side : {1, -1}) {
        part.centre = p.centre + left * (0.5 * m.legSpacing_m * side) + fwd * (swing * side);
        out.push_back(part);
      }
      break;
    }
  }
  return out;
}

double partDistance(const MoverPart& part, const Eigen::Vector2d& p) {
  if (part.kind == MoverShape::Box) return rectDistance(p, part.centre, part.hx_m, part.hy_m, part.yaw_rad);
  return std::max((p - part.centre).norm() - part.radius_m, 0.0);
}

double staticObstacleDistance(const World& world, const Eigen::Vector2d& p) {
  double d = 1e9;
  for (const auto& w : world.walls) d = std::min(d, segmentDistance(p, w.a, w.b));
  for (const auto& b : world.boxes) d = std::min(d, rectDistance(p, b.centre, 0.5 * b.sx_m, 0.5 * b.sy_m, b.yaw_rad));
  for (const auto& c : world.cylinders) d = std::min(d, std::max((p - c.centre).norm() - c.radius_m, 0.0));
  for (const auto& b : world.balls) d = std::min(d, std::max((p - b.centre).norm() - b.radius_m, 0.0));
  return d;
}

MovingObstacles::MovingObstacles(const World& world) : world_(&world) {
  for (const Mover& m : world.movers) {
    State s;
    s.velocity = m.velocity_mps;
    state_.push_back(s);
    MoverPose p;
    p.centre = m.position;
    if (m.motion == MoverMotion::Bounce && m.velocity_mps.norm() > 0)
      p.heading_rad = std::atan2(m.velocity_mps.y(), m.velocity_mps.x());
    poses_.push_back(p);
  }
  for (std::size_t i = 0; i < poses_.size(); ++i)
    if (world.movers[i].motion == MoverMotion::Path) poses_[i] = pathPose(i, state_[i]);
}

double MovingObstacles::distance(const Eigen::Vector2d& p) const {
  double d = 1e9;
  for (std::size_t i = 0; i < poses_.size(); ++i)
    for (const MoverPart& part : moverParts(world_->movers[i], poses_[i])) d = std::min(d, partDistance(part, p));
  return d;
}

double MovingObstacles::robotClearance(std::size_t i, const MoverPose& p, const Eigen::Vector2d& robot,
                                       double robotR) const {
  double d = 1e9;
  for (const MoverPart& part : moverParts(world_->movers[i], p)) d = std::min(d, partDistance(part, robot));
  return d - robotR;
}

void MovingObstacles::step(double dt_s, const Eigen::Vector2d& robot, double robotRadius_m) {
  struck_ = false;
  if (!(dt_s > 0)) return;
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    if (world_->movers[i].motion == MoverMotion::Bounce)
      stepBounce(i, dt_s, robot, robotRadius_m);
    else
      stepPath(i, dt_s, robot, robotRadius_m);
  }
}

// Straight motion; on contact with a static obstacle or the robot the velocity
// is mirrored about the contact normal (an elastic bounce off an immovable body)
// and the mover stays where it was for this step.
void MovingObstacles::stepBounce(std::size_t i, double dt, const Eigen::Vector2d& robot, double robotR) {
  const Mover& m = world_->movers[i];
  State& s = state_[i];
  MoverPose next = poses_[i];
  next.centre += s.velocity * dt;
  next.gait_rad += M_PI * s.velocity.norm() * dt / std::max(m.stride_m, 1e-3);
  // Footprint clearance of a pose from the static world: the worst over its parts.
  auto clearance = [&](const MoverPose& p) {
    double c = 1e9;
    for (const MoverPart& part : moverParts(m, p)) {
      const double reach = part.kind == MoverShape::Box ? std::hypot(part.hx_m, part.hy_m) : part.radius_m;
      c = std::min(c, staticObstacleDistance(*world_, part.centre) - reach);
    }
    return c;
  };
  Eigen::Vector2d normal(0, 0);
  if (robotClearance(i, next, robot, robotR) < 0) {
    normal = poses_[i].centre - robot;
    struck_ = true;
  } else if (clearance(next) < 0) {
    // Normal of the static obstacle: the distance field's gradient where the mover is.
    const double h = 1e-4;
    const Eigen::Vector2d c = poses_[i].centre;
    normal = {staticObstacleDistance(*world_, c + Eigen::Vector2d(h, 0)) -
                  staticObstacleDistance(*world_, c - Eigen::Vector2d(h, 0)),
              staticObstacleDistance(*world_, c + Eigen::Vector2d(0, h)) -
                  staticObstacleDistance(*world_, c - Eigen::Vector2d(0, h))};
    if (normal.norm() < 1e-12) normal = -s.velocity;  // stuck in a corner: straight back
  } else {
    poses_[i] = next;
    return;
  }
  normal.normalize();
  const double vn = s.velocity.dot(normal);
  if (vn < 0) s.velocity -= 2 * vn * normal;
  if (s.velocity.norm() > 0) poses_[i].heading_rad = std::atan2(s.velocity.y(), s.velocity.x());
}

MoverPose MovingObstacles::pathPose(std::size_t i, const State& s) const {
  const Mover& m = world_->movers[i];
  const int n = static_cast<int>(m.path.size());
  const Eigen::Vector2d a = m.path[static_cast<std::size_t>(s.segment)];
  const Eigen::Vector2d b = m.path[static_cast<std::size_t>((s.segment + 1) % n)];
  const Eigen::Vector2d e = b - a;
  MoverPose p;
  p.centre = a + e * (s.along_m / e.norm());
  const Eigen::Vector2d dir = e * static_cast<double>(s.direction);
  p.heading_rad = std::atan2(dir.y(), dir.x());
  p.gait_rad = M_PI * s.travelled_m / std::max(m.stride_m, 1e-3);
  return p;
}

// Walks along the waypoints; back and forth, or round the loop. The walker
// waits while its next pose would come nearer the robot than yield_m (and
// nearer than it is now), so it never walks into the robot; the robot can
// still drive into it.
void MovingObstacles::stepPath(std::size_t i, double dt, const Eigen::Vector2d& robot, double robotR) {
  const Mover& m = world_->movers[i];
  const int n = static_cast<int>(m.path.size());
  const int segments = m.loop ? n : n - 1;
  State s = state_[i];
  double remaining = m.speed_mps * dt;
  s.travelled_m += remaining;
  for (int guard = 0; remaining > 0 && guard < 4 * n; ++guard) {
    const double len = (m.path[static_cast<std::size_t>((s.segment + 1) % n)] - m.path[static_cast<std::size_t>(s.segment)]).norm();
    const double room = s.direction > 0 ? len - s.along_m : s.along_m;
    if (remaining <= room) {
      s.along_m += s.direction * remaining;
      break;
    }
    remaining -= room;
    if (s.direction > 0) {
      if (s.segment + 1 < segments) {
        ++s.segment, s.along_m = 0;
      } else if (m.loop) {
        s.segment = 0, s.along_m = 0;
      } else {
        s.direction = -1, s.along_m = len;
      }
    } else if (s.segment > 0) {
      --s.segment;
      s.along_m = (m.path[static_cast<std::size_t>(s.segment + 1)] - m.path[static_cast<std::size_t>(s.segment)]).norm();
    } else {
      s.direction = 1, s.along_m = 0;
    }
  }
  const MoverPose next = pathPose(i, s);
  const double now = robotClearance(i, poses_[i], robot, robotR), then = robotClearance(i, next, robot, robotR);
  if (then < m.yield_m && then < now) return;  // wait for the robot
  state_[i] = s;
  poses_[i] = next;
}

}  // namespace sightline::sim
