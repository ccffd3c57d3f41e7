// Li et al.'s MIBDM (seed 001 eqs 3-15, 23-24): ranging from the two parallel
// floor lines that four spots define. See four_spot.hpp.
#include "sightline/geometry/four_spot.hpp"

#include <cmath>
#include <limits>

namespace sightline {

MibdmSetup MibdmSetup::fromCamera(const CameraModel& cam, double halfSpacing_m, double hs_m) {
  MibdmSetup s;
  s.halfSpacing_m = halfSpacing_m;
  s.nMax = cam.width;
  s.thetaH_rad = std::atan(0.5 * cam.width / cam.fx);  // so that N_max/2 * cot(theta_H) = fx
  s.hs_m = hs_m;
  s.cx = cam.cx;
  s.fy = cam.fy;
  s.cy = cam.cy;
  s.imageHeight = cam.height;
  return s;
}

std::optional<Mibdm> Mibdm::fromSpots(const FourSpots& sp, const MibdmSetup& setup, std::string& error) {
  for (const auto& p : sp.px)
    if (!p.allFinite()) {
      error = "four-spot: a spot coordinate is not finite";
      return std::nullopt;
    }
  if (!(setup.halfSpacing_m > 0) || setup.nMax <= 0 || !(setup.thetaH_rad > 0 && setup.thetaH_rad < M_PI / 2) ||
      !(setup.fy > 0) || setup.imageHeight <= 0 || !(setup.visualDomain > 0 && setup.visualDomain <= 1)) {
    error = "four-spot: bad setup (D_s, N_max, theta_H, fy, image height or visual domain out of range)";
    return std::nullopt;
  }
  const auto& p = sp.px;
  if (std::abs(p[1].y() - p[0].y()) < 2 || std::abs(p[3].y() - p[2].y()) < 2) {
    error = "four-spot: the near and far spot of a line are on one scan line (< 2 px apart): no line";
    return std::nullopt;
  }
  Mibdm m;
  m.s_ = setup;
  m.spots_ = sp;
  const double n0 = m.nqp(p[0].y()), n2 = m.nqp(p[2].y());
  if (!(n0 > 2 && n2 > 2)) {
    error = "four-spot: the right spots (Ls3, Ls4) are not to the right of the left spots (Ls1, Ls2)";
    return std::nullopt;
  }
  // N_QP is linear in the row: n(y) = n0 + k (y - y0); it is 0 on the vanishing row.
  const double k = (m.nqp(p[0].y() + 1.0) - n0);
  const double fx = 0.5 * setup.nMax / std::tan(setup.thetaH_rad);
  const double A = (setup.cy - p[0].y()) * k + n0;  // tan(pitch) = A / (fy k)
  m.pitch_ = std::atan2(A, setup.fy * k);
  if (!(k > -1e-9) || m.pitch_ < -M_PI / 2 + 1e-6 || m.pitch_ > M_PI / 2 + 1e-6) {
    error = "four-spot: the lines diverge away from the robot (the spots are not on a floor seen from above)";
    return std::nullopt;
  }
  m.vpRow_ = k > 1e-12 ? p[0].y() - n0 / k : -std::numeric_limits<double>::infinity();
  const double aL = (p[1].x() - p[0].x()) / (p[1].y() - p[0].y());
  const double ucos = ((p[0].x() - setup.cx) * k - n0 * aL) * setup.fy / std::hypot(A, setup.fy * k);
  m.yaw_ = std::atan(-ucos / fx);
  return m;
}

double Mibdm::leftX(double y) const {
  const auto& p = spots_.px;
  return p[0].x() + (y - p[0].y()) * (p[1].x() - p[0].x()) / (p[1].y() - p[0].y());
}

double Mibdm::rightX(double y) const {
  const auto& p = spots_.px;
  return p[2].x() + (y - p[2].y()) * (p[3].x() - p[2].x()) / (p[3].y() - p[2].y());
}

double Mibdm::distanceEq7(double y) const {
  return s_.nMax / nqp(y) * s_.halfSpacing_m / std::tan(s_.thetaH_rad) - s_.hs_m;
}

double Mibdm::distance(double y) const {
  const double depth = s_.nMax / nqp(y) * s_.halfSpacing_m / std::tan(s_.thetaH_rad);
  const double yn = (y - s_.cy) / s_.fy;
  return depth * (std::cos(pitch_) - yn * std::sin(pitch_)) - s_.hs_m;
}

double Mibdm::width(double u1, double u2, double y) const { return std::abs(u2 - u1) / nqp(y) * 2 * s_.halfSpacing_m; }

double Mibdm::fromLeftLine(double u, double y) const { return (u - leftX(y)) / nqp(y) * 2 * s_.halfSpacing_m; }

bool Mibdm::inVisualDomain(double y) const {
  return y >= (1.0 - s_.visualDomain) * s_.imageHeight && y > vpRow_ + 1 && nqp(y) > 1;
}

std::optional<Eigen::Vector2d> mibdmFloorPoint(const Mibdm& m, double u, double y, double rigY_m, bool literal) {
  if (!m.inVisualDomain(y)) return std::nullopt;
  const double x = literal ? m.distanceEq7(y) : m.distance(y);
  return Eigen::Vector2d(x, rigY_m + m.setup().halfSpacing_m - m.fromLeftLine(u, y));
}

double wallToLeftLine(const Mibdm& m, double nPWl_px, double y) {
  return nPWl_px / m.nqp(y) * 2 * m.setup().halfSpacing_m;
}

Eigen::Vector2d ceilingArenaPoint(const Mibdm& m, const CeilingFrame& f, double u, double y) {
  return {f.hx_m + m.distance(y), f.leftLineY_m + m.fromLeftLine(u, y)};
}

Eigen::Vector2d mapFromOdometry(double ho_m, double dx_m, double theta_rad, double xr_m, double yr_m) {
  const double xo = ho_m * std::sin(theta_rad) + dx_m * std::cos(theta_rad);  // eq 12
  const double yo = ho_m * std::cos(theta_rad) - dx_m * std::sin(theta_rad);  // eq 13, as a rotation
  return {xr_m + xo, yr_m + yo};                                               // eqs 14, 15
}

Eigen::Vector2d mapPointFromOdometry(const Pose2D& robot, double x_m, double y_m) {
  return mapFromOdometry(x_m, -y_m, M_PI / 2 - robot.theta_rad, robot.x_m, robot.y_m);
}

double liRangeError(const Eigen::Vector2d& measured, const Eigen::Vector2d& truth) {
  return std::abs(measured.norm() - truth.norm());
}

double liRelativeError(const Eigen::Vector2d& measured, const Eigen::Vector2d& truth) {
  const double r = truth.norm();
  if (!(r > 0)) return std::numeric_limits<double>::quiet_NaN();
  return (measured - truth).norm() / r;
}

Eigen::Vector2d undistortToPixel(const CameraModel& cam, const Eigen::Vector2d& px) {
  if (!cam.hasDistortion()) return px;
  const Eigen::Vector2d xn = cam.undistortPixel(px);
  return {cam.fx * xn.x() + cam.cx, cam.fy * xn.y() + cam.cy};
}

}  // namespace sightline
