// Inverse perspective transform and the IPT feature classifier (seed 004 sec. 2).
#include "sightline/perception/features/ipt.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

namespace sightline::features {

CameraPose3D cameraPoseFromRobot(const CameraModel& cam, const Pose2D& robot) {
  const Eigen::Matrix3d worldFromRobot = Eigen::AngleAxisd(robot.theta_rad, Eigen::Vector3d::UnitZ()).matrix();
  CameraPose3D p;
  p.worldFromCamera = worldFromRobot * cam.robotFromCamera();
  p.centre_m = Eigen::Vector3d(robot.x_m, robot.y_m, 0.0) + worldFromRobot * cam.positionInRobot();
  return p;
}

std::optional<Eigen::Vector2d> floorFromNormalized(const CameraPose3D& pose, const Eigen::Vector2d& xn,
                                                   double maxRange_m) {
  // The ray c + t d meets z = 0 at t = -c_z / d_z (pinhole, flat floor: the IPT
  // of seed 004 sec. 2, after its refs. [6], [9]).
  const Eigen::Vector3d d = pose.worldFromCamera * Eigen::Vector3d(xn.x(), xn.y(), 1.0);
  const Eigen::Vector3d& c = pose.centre_m;
  if (c.z() <= 0.0 || d.z() >= -1e-12) return std::nullopt;
  const double t = -c.z() / d.z();
  const Eigen::Vector2d p(c.x() + t * d.x(), c.y() + t * d.y());
  if ((p - c.head<2>()).norm() > maxRange_m) return std::nullopt;
  return p;
}

std::optional<Eigen::Vector2d> floorFromPixel(const CameraModel& cam, const CameraPose3D& pose,
                                              const Eigen::Vector2d& px, double maxRange_m) {
  return floorFromNormalized(pose, cam.undistortPixel(px), maxRange_m);
}

double floorMetresPerPixel(const CameraPose3D& pose, const Eigen::Vector2d& xn, double f_px) {
  const double inf = std::numeric_limits<double>::infinity();
  const auto p0 = floorFromNormalized(pose, xn, 1e9);
  const auto pu = floorFromNormalized(pose, xn + Eigen::Vector2d(1.0 / f_px, 0), 1e9);
  const auto pv = floorFromNormalized(pose, xn + Eigen::Vector2d(0, 1.0 / f_px), 1e9);
  if (!p0 || !pu || !pv) return inf;
  return std::max((*pu - *p0).norm(), (*pv - *p0).norm());
}

const char* featureClassName(FeatureClass c) {
  switch (c) {
    case FeatureClass::Floor: return "floor";
    case FeatureClass::Obstacle: return "obstacle";
    case FeatureClass::Above: return "above_horizon";
    case FeatureClass::Far: return "far";
    case FeatureClass::Rejected: return "rejected";
  }
  return "?";
}

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& t) {
  Eigen::Matrix3d s;
  s << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  return s;
}

// Essential matrix of the pair from the two poses: x_cur^T E x_ref = 0 for
// normalised points (the epipolar constraint of seed 004 sec. 2, with F
// predicted by the odometry instead of estimated).
Eigen::Matrix3d essentialFromPoses(const CameraPose3D& ref, const CameraPose3D& cur) {
  const Eigen::Matrix3d R = cur.worldFromCamera.transpose() * ref.worldFromCamera;
  const Eigen::Vector3d t = cur.worldFromCamera.transpose() * (ref.centre_m - cur.centre_m);
  return skew(t) * R;
}

double sampsonDistance(const Eigen::Matrix3d& E, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector3d x1(a.x(), a.y(), 1.0), x2(b.x(), b.y(), 1.0);
  const Eigen::Vector3d Ex1 = E * x1, Etx2 = E.transpose() * x2;
  const double e = x2.dot(Ex1);
  const double den = Ex1.x() * Ex1.x() + Ex1.y() * Ex1.y() + Etx2.x() * Etx2.x() + Etx2.y() * Etx2.y();
  return den > 0 ? std::abs(e) / std::sqrt(den) : 0.0;
}

}  // namespace

void IptClassifier::classify(const CameraModel& cam, const CameraPose3D& ref, const CameraPose3D& cur,
                             const std::vector<cv::Point2f>& refPx, const std::vector<cv::Point2f>& curPx,
                             const IptClassifierParams& p, std::vector<ClassifiedFeature>& out) {
  const size_t n = std::min(refPx.size(), curPx.size());
  out.resize(n);
  refN_.resize(n);
  curN_.resize(n);
  const double f = 0.5 * (cam.fx + cam.fy);
  const Eigen::Matrix3d E = essentialFromPoses(ref, cur);
  const bool gate = p.epipolar_px > 0 && (ref.centre_m - cur.centre_m).norm() > 1e-6;
  for (size_t i = 0; i < n; ++i) {
    ClassifiedFeature& o = out[i];
    o = ClassifiedFeature{};
    o.refPx = refPx[i];
    o.curPx = curPx[i];
    refN_[i] = cam.undistortPixel({refPx[i].x, refPx[i].y});
    curN_[i] = cam.undistortPixel({curPx[i].x, curPx[i].y});
    o.cls = FeatureClass::Floor;  // provisional: "not rejected"
    if (gate && f * sampsonDistance(E, refN_[i], curN_[i]) > p.epipolar_px) o.cls = FeatureClass::Rejected;
  }
  if (p.ransac_px > 0) {
    // RANSAC fundamental matrix on the undistorted (ideal) pixels of the
    // surviving matches; its outliers are dropped (seed 004 sec. 2).
    refIdeal_.clear();
    curIdeal_.clear();
    ransacIdx_.clear();
    for (size_t i = 0; i < n; ++i) {
      if (out[i].cls == FeatureClass::Rejected) continue;
      refIdeal_.emplace_back(static_cast<float>(f * refN_[i].x() + cam.cx), static_cast<float>(f * refN_[i].y() + cam.cy));
      curIdeal_.emplace_back(static_cast<float>(f * curN_[i].x() + cam.cx), static_cast<float>(f * curN_[i].y() + cam.cy));
      ransacIdx_.push_back(static_cast<int>(i));
    }
    if (ransacIdx_.size() >= 15) {
      const cv::Mat F = cv::findFundamentalMat(refIdeal_, curIdeal_, cv::FM_RANSAC, p.ransac_px, 0.99, ransacMask_);
      if (!F.empty() && ransacMask_.total() == ransacIdx_.size())
        for (size_t k = 0; k < ransacIdx_.size(); ++k)
          if (ransacMask_.at<uchar>(static_cast<int>(k)) == 0) out[ransacIdx_[k]].cls = FeatureClass::Rejected;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    ClassifiedFeature& o = out[i];
    if (o.cls == FeatureClass::Rejected) continue;
    const auto a = floorFromNormalized(ref, refN_[i], p.maxRange_m);
    const auto b = floorFromNormalized(cur, curN_[i], p.maxRange_m);
    if (!a || !b) {
      // A ray that misses the floor: the point cannot lie on it (seed 004: the
      // floor hypothesis is false), though its disagreement is undefined. A
      // ray that meets it beyond the range: one pixel covers metres, the test
      // cannot decide.
      const bool missesA = !floorFromNormalized(ref, refN_[i], 1e12), missesB = !floorFromNormalized(cur, curN_[i], 1e12);
      o.cls = (missesA || missesB) ? FeatureClass::Above : FeatureClass::Far;
      continue;
    }
    o.floorCur = *b;
    o.disagreement_m = (*a - *b).norm();
    double thr = p.beta_m;
    if (p.trackError_px > 0) {
      const double mpp = std::max(floorMetresPerPixel(ref, refN_[i], f), floorMetresPerPixel(cur, curN_[i], f));
      thr = std::max(thr, p.trackError_px * mpp);
    }
    o.threshold_m = thr;
    o.cls = o.disagreement_m > thr ? FeatureClass::Obstacle : FeatureClass::Floor;
  }
}

}  // namespace sightline::features
