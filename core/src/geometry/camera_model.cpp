#include "sightline/geometry/camera_model.hpp"

#include <cmath>

#include <opencv2/calib3d.hpp>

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
  if (!hasDistortion()) return {(px.x() - cx) / fx, (px.y() - cy) / fy};
  const std::vector<cv::Point2d> xn = undistortPixels({cv::Point2d(px.x(), px.y())});
  return {xn[0].x, xn[0].y};
}

std::vector<cv::Point2d> CameraModel::undistortPixels(const std::vector<cv::Point2d>& px) const {
  std::vector<cv::Point2d> out(px.size());
  if (px.empty()) return out;
  if (!hasDistortion()) {
    for (size_t i = 0; i < px.size(); ++i) out[i] = {(px[i].x - cx) / fx, (px[i].y - cy) / fy};
    return out;
  }
  const cv::Matx33d K(fx, 0, cx, 0, fy, cy, 0, 0, 1);
  const cv::Vec<double, 5> D(dist[0], dist[1], dist[2], dist[3], dist[4]);
  // OpenCV's fixed-point inverse of the plumb_bob model; 20 iterations (the
  // default 5 leaves a visible error at the corners of wide lenses).
  cv::undistortPoints(px, out, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT, 20, 0));
  return out;
}

std::optional<Eigen::Vector2d> CameraModel::projectCamera(const Eigen::Vector3d& pc) const {
  if (pc.z() <= 1e-9) return std::nullopt;
  return distortNormalized({pc.x() / pc.z(), pc.y() / pc.z()});
}

std::optional<Eigen::Vector2d> CameraModel::projectRobot(const Eigen::Vector3d& pr) const {
  return RobotProjector(*this)(pr);
}

Eigen::Vector3d CameraModel::rayInRobot(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d xn = undistortPixel(px);
  return (robotFromCamera() * Eigen::Vector3d(xn.x(), xn.y(), 1.0)).normalized();
}

}  // namespace sightline
