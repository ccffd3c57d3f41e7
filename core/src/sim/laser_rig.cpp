#include "sightline/sim/laser_rig.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "sightline/sim/movers.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::sim {

namespace {

struct Best {
  std::optional<SurfaceHit> hit;
  double tMin;
  void offer(double t, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector3d n) {
    if (!(t > tMin) || (hit && t >= hit->t)) return;
    if (n.dot(d) > 0) n = -n;
    hit = SurfaceHit{t, o + t * d, n.normalized()};
  }
};

void hitWall(Best& b, const Wall& w, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector2d ab = w.b - w.a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0) return;
  const Eigen::Vector3d n(-ab.y(), ab.x(), 0);
  const double denom = n.dot(d);
  if (std::abs(denom) < 1e-12) return;
  const double t = n.dot(Eigen::Vector3d(w.a.x(), w.a.y(), 0) - o) / denom;
  const Eigen::Vector3d p = o + t * d;
  const double s = (p.head<2>() - w.a).dot(ab) / len2;
  if (s >= 0 && s <= 1 && p.z() >= 0 && p.z() <= w.height_m) b.offer(t, o, d, n);
}

// Oriented box on the floor: centre, half sizes, yaw, height (slab method).
void hitBox(Best& b, const Eigen::Vector2d& c, double hx, double hy, double yaw, double h, const Eigen::Vector3d& o,
            const Eigen::Vector3d& d) {
  const double cs = std::cos(yaw), sn = std::sin(yaw);
  const Eigen::Vector3d ol(cs * (o.x() - c.x()) + sn * (o.y() - c.y()), -sn * (o.x() - c.x()) + cs * (o.y() - c.y()), o.z());
  const Eigen::Vector3d dl(cs * d.x() + sn * d.y(), -sn * d.x() + cs * d.y(), d.z());
  const double lo[3] = {-hx, -hy, 0}, hi[3] = {hx, hy, h};
  double tn = -1e300, tf = 1e300;
  int axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(dl[k]) < 1e-15) {
      if (ol[k] < lo[k] || ol[k] > hi[k]) return;
      continue;
    }
    double t0 = (lo[k] - ol[k]) / dl[k], t1 = (hi[k] - ol[k]) / dl[k];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > tn) tn = t0, axis = k;
    tf = std::min(tf, t1);
  }
  if (tn > tf || axis < 0) return;
  Eigen::Vector3d nl = Eigen::Vector3d::Zero();
  nl[axis] = 1;
  b.offer(tn, o, d, Eigen::Vector3d(cs * nl.x() - sn * nl.y(), sn * nl.x() + cs * nl.y(), nl.z()));
}

void hitCylinder(Best& b, const Eigen::Vector2d& c, double r, double h, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector2d q = o.head<2>() - c, dd = d.head<2>();
  const double A = dd.squaredNorm(), B = 2 * q.dot(dd), C = q.squaredNorm() - r * r;
  if (A > 1e-15) {
    const double disc = B * B - 4 * A * C;
    if (disc >= 0) {
      const double t = (-B - std::sqrt(disc)) / (2 * A);
      const Eigen::Vector3d p = o + t * d;
      if (p.z() >= 0 && p.z() <= h) b.offer(t, o, d, Eigen::Vector3d(p.x() - c.x(), p.y() - c.y(), 0));
    }
  }
  if (std::abs(d.z()) > 1e-15) {  // top cap
    const double t = (h - o.z()) / d.z();
    const Eigen::Vector3d p = o + t * d;
    if ((p.head<2>() - c).squaredNorm() <= r * r) b.offer(t, o, d, Eigen::Vector3d::UnitZ());
  }
}

void hitBall(Best& b, const Eigen::Vector2d& c, double r, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector3d q = o - Eigen::Vector3d(c.x(), c.y(), r);
  const double B = q.dot(d), C = q.squaredNorm() - r * r, disc = B * B - C;
  if (disc < 0) return;
  const double t = -B - std::sqrt(disc);
  b.offer(t, o, d, q + t * d);
}

Eigen::Vector3d toWorld(const Pose2D& p, const Eigen::Vector3d& r) {
  const double c = std::cos(p.theta_rad), s = std::sin(p.theta_rad);
  return {p.x_m + c * r.x() - s * r.y(), p.y_m + s * r.x() + c * r.y(), r.z()};
}
Eigen::Vector3d toRobot(const Pose2D& p, const Eigen::Vector3d& w) {
  const double c = std::cos(p.theta_rad), s = std::sin(p.theta_rad), dx = w.x() - p.x_m, dy = w.y() - p.y_m;
  return {c * dx + s * dy, -s * dx + c * dy, w.z()};
}

}  // namespace

std::optional<SurfaceHit> castRay(const World& world, const std::vector<MoverPose>& movers, const Eigen::Vector3d& o,
                                  const Eigen::Vector3d& d, double tMin) {
  Best b{std::nullopt, tMin};
  if (d.z() < 0 && o.z() > 0) b.offer(-o.z() / d.z(), o, d, Eigen::Vector3d::UnitZ());
  for (const Wall& w : world.walls) hitWall(b, w, o, d);
  for (const Box& x : world.boxes) hitBox(b, x.centre, 0.5 * x.sx_m, 0.5 * x.sy_m, x.yaw_rad, x.sz_m, o, d);
  for (const Cylinder& x : world.cylinders) hitCylinder(b, x.centre, x.radius_m, x.height_m, o, d);
  for (const Ball& x : world.balls) hitBall(b, x.centre, x.radius_m, o, d);
  if (!world.movers.empty()) {
    const std::vector<MoverPose> start = movers.size() == world.movers.size() ? movers : MovingObstacles(world).poses();
    for (size_t i = 0; i < world.movers.size() && i < start.size(); ++i)
      for (const MoverPart& p : moverParts(world.movers[i], start[i])) {
        if (p.kind == MoverShape::Box) hitBox(b, p.centre, p.hx_m, p.hy_m, p.yaw_rad, p.height_m, o, d);
        else if (p.kind == MoverShape::Ball) hitBall(b, p.centre, p.radius_m, o, d);
        else hitCylinder(b, p.centre, p.radius_m, p.height_m, o, d);
      }
  }
  return b.hit;
}

std::vector<LaserSpot> laserSpots(const World& world, const CameraModel& cam, const LaserRig& rig, const Pose2D& robot,
                                  const std::vector<MoverPose>& movers) {
  std::vector<LaserSpot> out;
  const Eigen::Vector3d dirW = toWorld({0, 0, robot.theta_rad}, rig.direction());
  const Eigen::Vector3d camW = toWorld(robot, cam.positionInRobot());
  for (int i = 0; i < 4; ++i) {
    LaserSpot s;
    s.beam = i;
    s.hit = castRay(world, movers, toWorld(robot, rig.origin(i)), dirW);
    if (s.hit) {
      const Eigen::Vector3d toCam = camW - s.hit->point;
      const double dist = toCam.norm();
      const auto px = cam.projectRobot(toRobot(robot, s.hit->point));
      const auto block = castRay(world, movers, camW, -toCam / dist);
      s.visible = px && px->x() >= 0 && px->y() >= 0 && px->x() <= cam.width - 1 && px->y() <= cam.height - 1 &&
                  s.hit->normal.dot(toCam) > 0 && (!block || block->t > dist - 2e-3);
      if (px) s.pixel = *px;
    }
    out.push_back(s);
  }
  return out;
}

void drawLaserSpots(cv::Mat3b& image, const World& world, const CameraModel& cam, const LaserRig& rig,
                    const Pose2D& robot, const std::vector<MoverPose>& movers) {
  if (!rig.enabled || image.empty()) return;
  const double sigma = 0.5 * rig.spotRadius_m, eps = 1e-3;
  for (const LaserSpot& s : laserSpots(world, cam, rig, robot, movers)) {
    if (!s.visible) continue;
    // The spot's footprint on its surface, projected: covariance J diag(sigma^2) J^T (+ blur).
    const Eigen::Vector3d n = s.hit->normal;
    const Eigen::Vector3d t1 = (std::abs(n.z()) < 0.9 ? n.cross(Eigen::Vector3d::UnitZ()) : n.cross(Eigen::Vector3d::UnitX())).normalized();
    const Eigen::Vector3d t2 = n.cross(t1);
    Eigen::Matrix2d J;
    for (int k = 0; k < 2; ++k) {
      const auto q = cam.projectRobot(toRobot(robot, s.hit->point + eps * (k == 0 ? t1 : t2)));
      if (!q) return;
      J.col(k) = (*q - s.pixel) / eps;
    }
    const Eigen::Matrix2d cov = sigma * sigma * J * J.transpose() + 0.25 * Eigen::Matrix2d::Identity();
    const Eigen::Matrix2d inv = cov.inverse();
    const double reach = 3.5 * std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues().maxCoeff());
    const int u0 = std::max(0, static_cast<int>(std::floor(s.pixel.x() - reach)));
    const int u1 = std::min(image.cols - 1, static_cast<int>(std::ceil(s.pixel.x() + reach)));
    const int v0 = std::max(0, static_cast<int>(std::floor(s.pixel.y() - reach)));
    const int v1 = std::min(image.rows - 1, static_cast<int>(std::ceil(s.pixel.y() + reach)));
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const Eigen::Vector2d e(u - s.pixel.x(), v - s.pixel.y());
        const double g = rig.gain * 255.0 * std::exp(-0.5 * e.dot(inv * e));
        cv::Vec3b& p = image(v, u);
        for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uchar>(p[c] + g * rig.colour[c]);
      }
  }
}

}  // namespace sightline::sim
