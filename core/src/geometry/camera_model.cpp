#include "sightline/geometry/camera_model.hpp"

#include <cmath>

namespace sightline {
namespace {
constexpr double kDeg = M_PI / 180.0;
}

CameraModel CameraModel::withFov(int width, int height, double hfov_deg, Mount mount) {
  CameraModel c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * hfov_deg * kDeg);
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  c.mount = mount;
  return c;
}

Eigen::Matrix3d CameraModel::robotFromCamera() const {
  // Base alignment: camera z -> robot +x, camera x -> robot -y, camera y -> robot -z.
  Eigen::Matrix3d base;
  base << 0, 0, 1,  //
      -1, 0, 0,     //
      0, -1, 0;
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(mount.yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).matrix();
  // Positive rotation about +y turns +x toward -z: positive pitch looks down.
  const Eigen::Matrix3d pitch = Eigen::AngleAxisd(mount.pitch_deg * kDeg, Eigen::Vector3d::UnitY()).matrix();
  const Eigen::Matrix3d roll = Eigen::AngleAxisd(mount.roll_deg * kDeg, Eigen::Vector3d::UnitX()).matrix();
  return yaw * pitch * roll * base;
}

Eigen::Vector3d CameraModel::positionInRobot() const { return {mount.x_m, mount.y_m, mount.height_m}; }

bool CameraModel::hasDistortion() const {
  for (double d : dist)
    if (d != 0.0) return true;
  return false;
}

Eigen::Vector2d CameraModel::distortNormalized(const Eigen::Vector2d& xn) const {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {fx * xd + cx, fy * yd + cy};
}

Eigen::Vector2d CameraModel::undistortPixel(const Eigen::Vector2d& px) const {
  const double xd = (px.x() - cx) / fx, yd = (px.y() - cy) / fy;
  if (!hasDistortion()) return {xd, yd};
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  double x = xd, y = yd;
  // Fixed-point iteration as in cv::undistortPoints; converges for the
  // moderate distortion of ordinary lenses.
  for (int i = 0; i < 20; ++i) {
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  return {x, y};
}

std::optional<Eigen::Vector2d> CameraModel::projectCamera(const Eigen::Vector3d& pc) const {
  if (pc.z() <= 1e-9) return std::nullopt;
  return distortNormalized({pc.x() / pc.z(), pc.y() / pc.z()});
}

std::optional<Eigen::Vector2d> CameraModel::projectRobot(const Eigen::Vector3d& pr) const {
  const Eigen::Vector3d pc = robotFromCamera().transpose() * (pr - positionInRobot());
  return projectCamera(pc);
}

Eigen::Vector3d CameraModel::rayInRobot(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d xn = undistortPixel(px);
  return (robotFromCamera() * Eigen::Vector3d(xn.x(), xn.y(), 1.0)).normalized();
}

}  // namespace sightline
