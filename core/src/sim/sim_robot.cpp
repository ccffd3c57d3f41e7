#include "sightline/sim/sim_robot.hpp"

#include <algorithm>
#include <cmath>

namespace sightline::sim {
namespace {

constexpr double kMaxSubstep_s = 0.01;

double clampAbs(double v, double limit) { return std::clamp(v, -limit, limit); }

// Moves `v` toward `target` by at most `maxDelta`.
double approach(double v, double target, double maxDelta) { return v + clampAbs(target - v, maxDelta); }

double pointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double len2 = e.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(e) / len2, 0.0, 1.0) : 0.0;
  return (a + t * e - p).norm();
}

// Unicycle motion over dt with constant (v, w): exact arc.
Pose2D integrate(const Pose2D& p, double v, double w, double dt) {
  Pose2D q = p;
  const double dth = w * dt;
  if (std::abs(dth) < 1e-9) {
    q.x_m += v * dt * std::cos(p.theta_rad + 0.5 * dth);
    q.y_m += v * dt * std::sin(p.theta_rad + 0.5 * dth);
  } else {
    const double r = v / w;
    q.x_m += r * (std::sin(p.theta_rad + dth) - std::sin(p.theta_rad));
    q.y_m += -r * (std::cos(p.theta_rad + dth) - std::cos(p.theta_rad));
  }
  q.theta_rad = wrapAngle(p.theta_rad + dth);
  return q;
}

}  // namespace

bool discCollides(const World& world, double x_m, double y_m, double radius_m) {
  const Eigen::Vector2d p(x_m, y_m);
  for (const auto& w : world.walls)
    if (pointSegmentDistance(p, w.a, w.b) < radius_m) return true;
  for (const auto& b : world.boxes) {
    // Distance from the disc centre to the rotated rectangle.
    const Eigen::Vector2d d = p - b.centre;
    const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
    const double lx = c * d.x() + s * d.y(), ly = -s * d.x() + c * d.y();
    const double ex = std::max(std::abs(lx) - 0.5 * b.sx_m, 0.0), ey = std::max(std::abs(ly) - 0.5 * b.sy_m, 0.0);
    if (ex * ex + ey * ey < radius_m * radius_m) return true;
  }
  for (const auto& c : world.cylinders)
    if ((p - c.centre).norm() < radius_m + c.radius_m) return true;
  for (const auto& b : world.balls)
    if ((p - b.centre).norm() < radius_m + b.radius_m) return true;
  return false;
}

SimRobot::SimRobot(const World& world, const RobotSpec& spec, const Pose2D& start, std::uint64_t seed)
    : world_(&world), spec_(spec), movers_(world), pose_(start), odom_(start), rng_(seed) {
  std::normal_distribution<double> n(0.0, 1.0);
  // A fixed scale error per run (like a wheel-diameter calibration error) plus a
  // random walk per metre travelled makes odometry drift like a real robot's.
  biasV_ = 0.5 * spec_.odomNoiseV * n(rng_);
  biasW_ = 0.5 * spec_.odomNoiseW * n(rng_);
}

void SimRobot::setCommand(const Twist& cmd) {
  cmd_.v_mps = std::isfinite(cmd.v_mps) ? clampAbs(cmd.v_mps, spec_.maxV_mps) : 0.0;
  cmd_.w_radps = std::isfinite(cmd.w_radps) ? clampAbs(cmd.w_radps, spec_.maxW_radps) : 0.0;
}

void SimRobot::resetOdometry() { odom_ = pose_; }

void SimRobot::step(double dt_s) {
  if (!(dt_s > 0) || !std::isfinite(dt_s)) return;
  const int n = std::max(1, static_cast<int>(std::ceil(dt_s / kMaxSubstep_s - 1e-9)));
  for (int i = 0; i < n; ++i) advance(dt_s / n);
}

bool SimRobot::blocked(const Pose2D& p) const {
  return discCollides(*world_, p.x_m, p.y_m, spec_.radius_m) ||
         (!movers_.empty() && movers_.discCollides({p.x_m, p.y_m}, spec_.radius_m));
}

BumpState SimRobot::bumpState() const {
  BumpState b;
  b.stalled = t_ - lastStall_s_ <= kBumpHold_s;
  const bool bumped = contact_ || t_ - lastContact_s_ <= kBumpHold_s;
  b.front = bumped && contactFront_;
  b.rear = bumped && !contactFront_;
  return b;
}

// Contact begins with a blocked move or a mover's hit and lasts until the robot
// is kContact_m clear of every obstacle; each beginning is one collision.
void SimRobot::updateContact(bool hit, bool stalled, double dt) {
  const Eigen::Vector2d c(pose_.x_m, pose_.y_m);
  const double r = spec_.radius_m + kContact_m;
  const bool touching = hit || discCollides(*world_, c.x(), c.y(), r) || (!movers_.empty() && movers_.discCollides(c, r));
  const bool wasContact = contact_;
  contact_ = touching && (contact_ || hit);
  if (contact_ && !wasContact) ++collisions_;
  if (stalled) lastStall_s_ = t_;
  if (!contact_) return;
  contactTime_s_ += dt;
  lastContact_s_ = t_;
  // Which half of the bumper ring: probe the footprint's front and rear halves.
  const double h = spec_.radius_m * 0.5, ct = std::cos(pose_.theta_rad), st = std::sin(pose_.theta_rad);
  auto near = [&](double sgn) {
    const double x = c.x() + sgn * h * ct, y = c.y() + sgn * h * st, rr = spec_.radius_m - h + 2 * kContact_m;
    return discCollides(*world_, x, y, rr) || (!movers_.empty() && movers_.discCollides({x, y}, rr));
  };
  if (near(1)) contactFront_ = true;
  else if (near(-1)) contactFront_ = false;
}

void SimRobot::advance(double dt) {
  if (!movers_.empty()) movers_.step(dt, {pose_.x_m, pose_.y_m}, spec_.radius_m);
  vel_.v_mps = approach(vel_.v_mps, cmd_.v_mps, spec_.maxAcc_mps2 * dt);
  vel_.w_radps = approach(vel_.w_radps, cmd_.w_radps, spec_.maxWAcc_radps2 * dt);
  const Pose2D from = pose_;
  Pose2D to = integrate(from, vel_.v_mps, vel_.w_radps, dt);
  double travelled = 1.0;  // fraction of the step actually moved
  bool hit = false;
  if (blocked(to)) {
    // Bisect for the furthest collision-free point so the robot stops at the
    // obstacle rather than one step short of it.
    double lo = 0, hi = 1;
    for (int k = 0; k < 14; ++k) {
      const double mid = 0.5 * (lo + hi);
      const Pose2D p = integrate(from, vel_.v_mps, vel_.w_radps, mid * dt);
      (blocked(p) ? hi : lo) = mid;
    }
    travelled = lo;
    to = integrate(from, vel_.v_mps, vel_.w_radps, lo * dt);
    hit = true;
  }
  colliding_ = hit || movers_.struckRobot();
  const double ds = vel_.v_mps * dt * travelled, dth = vel_.w_radps * dt * travelled;
  if (hit) vel_ = {};
  pose_ = to;
  t_ += dt;
  updateContact(colliding_, hit, dt);
  integrateOdometry(ds, dth);
}

// The wheel encoders see the actual motion, with scale errors and noise.
void SimRobot::integrateOdometry(double ds, double dth) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double dsO = ds * (1 + biasV_) + spec_.odomNoiseV * std::sqrt(std::abs(ds) * 1.0) * n(rng_);
  const double dthO = dth * (1 + biasW_) + spec_.odomNoiseW * std::sqrt(std::abs(dth) * 1.0) * n(rng_) +
                      spec_.odomNoiseW * std::sqrt(std::abs(ds) * 1.0) * n(rng_);
  const double mid = odom_.theta_rad + 0.5 * dthO;
  odom_.x_m += dsO * std::cos(mid);
  odom_.y_m += dsO * std::sin(mid);
  odom_.theta_rad = wrapAngle(odom_.theta_rad + dthO);
}

}  // namespace sightline::sim
