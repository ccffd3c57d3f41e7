#include "sightline/perception/two_frame/ground_homography.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace sightline::two_frame {
namespace {

cv::Matx33d intrinsics(const CameraModel& cam) { return {cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1}; }

// Camera-frame coordinates of a robot-frame point: R^T (p - c).
Eigen::Vector3d robotToCamera(const CameraModel& cam, const Eigen::Vector3d& p) {
  return cam.robotFromCamera().transpose() * (p - cam.positionInRobot());
}

}  // namespace

cv::Matx33d floorToPixelMatrix(const CameraModel& cam) {
  // Seed 002 eq. 5 with Z = 0: the camera-frame point of floor point (X, Y, 0)
  // is R^T [X Y 0]^T - R^T c = [a1 a2 -R^T c] [X Y 1]^T.
  const Eigen::Matrix3d rt = cam.robotFromCamera().transpose();
  const Eigen::Vector3d t = -rt * cam.positionInRobot();
  cv::Matx33d e;
  for (int r = 0; r < 3; ++r) {
    e(r, 0) = rt(r, 0);
    e(r, 1) = rt(r, 1);
    e(r, 2) = t(r);
  }
  return intrinsics(cam) * e;
}

cv::Matx33d planarMotion(const Pose2D& from, const Pose2D& to) {
  // Seed 002 eq. 6: X' = R X + T with R the rotation by -(theta_to - theta_from)
  // and T the displacement expressed in the `to` robot frame.
  const double dth = from.theta_rad - to.theta_rad;
  const double c = std::cos(dth), s = std::sin(dth);
  const double ct = std::cos(to.theta_rad), st = std::sin(to.theta_rad);
  const double dx = from.x_m - to.x_m, dy = from.y_m - to.y_m;
  const double tx = ct * dx + st * dy, ty = -st * dx + ct * dy;
  return {c, -s, tx, s, c, ty, 0, 0, 1};
}

cv::Matx33d groundHomography(const CameraModel& cam, const Pose2D& ref, const Pose2D& cur) {
  // Seed 002 eq. 8: H = M [r1 r2 T] M^-1.
  const cv::Matx33d m = floorToPixelMatrix(cam);
  cv::Matx33d h = m * planarMotion(ref, cur) * m.inv();
  if (std::abs(h(2, 2)) > 1e-12) h *= 1.0 / h(2, 2);
  return h;
}

cv::Vec3d epipoleInCurrent(const CameraModel& cam, const Pose2D& ref, const Pose2D& cur) {
  // Reference camera centre in the current robot frame (planar motion, same height).
  const cv::Matx33d m = planarMotion(ref, cur);
  const Eigen::Vector3d c = cam.positionInRobot();
  const cv::Vec3d cr = m * cv::Vec3d(c.x(), c.y(), 1.0);
  const Eigen::Vector3d pc = robotToCamera(cam, {cr[0], cr[1], c.z()});
  return intrinsics(cam) * cv::Vec3d(pc.x(), pc.y(), pc.z());
}

cv::Vec2f epipolarDirection(const cv::Vec3d& e, double u, double v) {
  // The line through (u, v) and e: direction (u, v) * e_z - (e_x, e_y).
  const double dx = u * e[2] - e[0], dy = v * e[2] - e[1];
  const double n = std::hypot(dx, dy);
  if (n < 1e-9) return {1.0f, 0.0f};
  return {static_cast<float>(dx / n), static_cast<float>(dy / n)};
}

std::optional<cv::Point2d> applyHomography(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  if (std::abs(q[2]) < 1e-12) return std::nullopt;
  return cv::Point2d(q[0] / q[2], q[1] / q[2]);
}

cv::Matx33d scaleMatrix(double scale) {
  const double o = 0.5 * scale - 0.5;
  return {scale, 0, o, 0, scale, o, 0, 0, 1};
}

bool UndistortMaps::update(const CameraModel& cam, double scale) {
  if (cam_ && *cam_ == cam && scale == scale_) return false;
  cam_ = cam;
  scale_ = scale;
  identity_ = !cam.hasDistortion();
  full_ = {cam.width, cam.height};
  working_ = {std::max(1, static_cast<int>(std::lround(cam.width * scale))),
              std::max(1, static_cast<int>(std::lround(cam.height * scale)))};
  toWorkX_.release();
  toWorkY_.release();
  toCamX_.release();
  toCamY_.release();
  if (identity_) return true;
  // Working undistorted pixel -> distorted camera pixel, and distorted camera
  // pixel -> working undistorted pixel (the camera model's own distortion).
  cv::Mat2f tw(working_), tc(full_);
  for (int v = 0; v < working_.height; ++v)
    for (int u = 0; u < working_.width; ++u) {
      const double uf = (u + 0.5) / scale - 0.5, vf = (v + 0.5) / scale - 0.5;
      const Eigen::Vector2d d = cam.distortNormalized({(uf - cam.cx) / cam.fx, (vf - cam.cy) / cam.fy});
      tw(v, u) = cv::Vec2f(static_cast<float>(d.x()), static_cast<float>(d.y()));
    }
  for (int v = 0; v < full_.height; ++v)
    for (int u = 0; u < full_.width; ++u) {
      const Eigen::Vector2d n = cam.undistortPixel({static_cast<double>(u), static_cast<double>(v)});
      const double uu = cam.fx * n.x() + cam.cx, vu = cam.fy * n.y() + cam.cy;
      tc(v, u) = cv::Vec2f(static_cast<float>(scale * (uu + 0.5) - 0.5), static_cast<float>(scale * (vu + 0.5) - 0.5));
    }
  cv::convertMaps(tw, cv::noArray(), toWorkX_, toWorkY_, CV_16SC2);
  cv::convertMaps(tc, cv::noArray(), toCamX_, toCamY_, CV_16SC2);
  return true;
}

void UndistortMaps::toWorking(const cv::Mat& in, cv::Mat& out) const {
  if (in.size() != full_) throw std::invalid_argument("UndistortMaps::toWorking: frame size differs from the camera's");
  if (!identity_) {
    cv::remap(in, out, toWorkX_, toWorkY_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  } else if (working_ == full_) {
    in.copyTo(out);
  } else {
    cv::resize(in, out, working_, 0, 0, cv::INTER_AREA);
  }
}

void UndistortMaps::toCamera(const cv::Mat& in, cv::Mat& out, int interpolation) const {
  if (in.size() != working_) throw std::invalid_argument("UndistortMaps::toCamera: image is not of the working size");
  if (!identity_) {
    cv::remap(in, out, toCamX_, toCamY_, interpolation, cv::BORDER_REPLICATE);
  } else if (working_ == full_) {
    in.copyTo(out);
  } else {
    cv::resize(in, out, full_, 0, 0, interpolation);
  }
}

cv::Rect UndistortMaps::toCamera(const cv::Mat& in, cv::Mat& out, int interpolation, const cv::Rect& roi) const {
  if (in.size() != working_) throw std::invalid_argument("UndistortMaps::toCamera: image is not of the working size");
  const cv::Rect all(cv::Point(0, 0), full_);
  const cv::Rect r = roi & cv::Rect(cv::Point(0, 0), working_);
  if (r.empty()) return {};
  if (identity_ || toWorkX_.empty()) {
    toCamera(in, out, interpolation);
    return all;
  }
  // Camera pixels that see the working region: the fixed-point working ->
  // camera map on the region's border (a lens map takes a region's border to
  // the border of its image), widened by the interpolation's reach.
  int x0 = full_.width, y0 = full_.height, x1 = -1, y1 = -1;
  auto take = [&](int u, int v) {
    const cv::Vec2s c = toWorkX_.at<cv::Vec2s>(v, u);
    x0 = std::min<int>(x0, c[0]);
    y0 = std::min<int>(y0, c[1]);
    x1 = std::max<int>(x1, c[0]);
    y1 = std::max<int>(y1, c[1]);
  };
  for (int u = r.x; u < r.x + r.width; ++u) {
    take(u, r.y);
    take(u, r.y + r.height - 1);
  }
  for (int v = r.y; v < r.y + r.height; ++v) {
    take(r.x, v);
    take(r.x + r.width - 1, v);
  }
  // Camera pixels beyond the working image's edge replicate its edge pixels.
  if (r.x == 0) x0 = 0;
  if (r.y == 0) y0 = 0;
  if (r.x + r.width == working_.width) x1 = full_.width - 1;
  if (r.y + r.height == working_.height) y1 = full_.height - 1;
  const int m = static_cast<int>(std::ceil(1.0 / scale_)) + 2;
  const cv::Rect cr = cv::Rect(cv::Point(x0 - m, y0 - m), cv::Point(x1 + m + 1, y1 + m + 1)) & all;
  if (cr.empty()) return {};
  out.create(full_, in.type());
  cv::Mat dst = out(cr);
  cv::remap(in, dst, toCamX_(cr), toCamY_(cr), interpolation, cv::BORDER_REPLICATE);
  return cr;
}

}  // namespace sightline::two_frame
