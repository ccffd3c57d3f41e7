#pragma once
// Inverse perspective transform (IPT) of image features onto the floor and
// Bonin-Font & Ortiz's feature classifier (seed 004, sec. 2): a feature matched
// between two views is assumed to lie on the floor and back-projected from
// both; the two floor points coincide when the assumption holds and differ when
// the scene point is elevated. A disagreement above beta (20 mm in the paper)
// marks an obstacle feature.
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/common/types.hpp"
#include "sightline/geometry/camera_model.hpp"

namespace sightline::features {

// Camera pose in a floor-aligned world frame: the floor is z = 0, z up.
// worldFromCamera maps OpenCV camera-frame vectors (x columns, y rows, z
// optical axis) into the world; centre_m is the optical centre.
struct CameraPose3D {
  Eigen::Matrix3d worldFromCamera = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
};

// The camera pose for a planar robot pose (odometry) and the camera's mount.
CameraPose3D cameraPoseFromRobot(const CameraModel& cam, const Pose2D& robot);

// IPT of an undistorted normalised image point (x/z, y/z) onto the floor, in
// world coordinates; nullopt if the ray does not meet the floor in front of
// the camera or meets it farther than maxRange_m from the camera (at or near
// the horizon, where the transform is meaningless).
std::optional<Eigen::Vector2d> floorFromNormalized(const CameraPose3D& pose, const Eigen::Vector2d& xn,
                                                   double maxRange_m = 30.0);
// Same for a (distorted) pixel of `cam`.
std::optional<Eigen::Vector2d> floorFromPixel(const CameraModel& cam, const CameraPose3D& pose,
                                              const Eigen::Vector2d& px, double maxRange_m = 30.0);

enum class FeatureClass : std::uint8_t {
  Floor,     // both floor points agree within the threshold
  Obstacle,  // they disagree: an elevated scene point
  Above,     // the ray of either view does not meet the floor (at/above the horizon)
  Far,       // it meets the floor beyond the IPT's range: undecidable, ignored
  Rejected,  // dropped as a bad match (epipolar / RANSAC)
};
const char* featureClassName(FeatureClass c);

// One matched feature and its classification. Pixels are as seen (distorted).
struct ClassifiedFeature {
  cv::Point2f refPx, curPx;        // reference (earlier) and current view
  FeatureClass cls = FeatureClass::Rejected;
  double disagreement_m = 0;       // |floor(ref) - floor(cur)|, 0 unless both exist
  double threshold_m = 0;          // the threshold applied to this feature
  Eigen::Vector2d floorCur{0, 0};  // world floor point of the current view (if not Above)
};

struct IptClassifierParams {
  double beta_m = 0.02;          // seed 004 sec. 4: the optimum beta, 20 mm
  // Tracking error (px) whose floor footprint raises the threshold above beta
  // where one pixel covers more floor than beta (far features): threshold =
  // max(beta, trackError_px * metres-per-pixel at the feature). 0 = beta only.
  double trackError_px = 1.0;
  double maxRange_m = 5.0;       // beyond this range a feature is Far (not classified)
  double epipolar_px = 4.0;      // odometry-predicted epipolar gate (Sampson, px); 0 = off
  double ransac_px = 0.0;        // RANSAC fundamental-matrix threshold (px); 0 = off
};

// Classifies matched pairs (ref -> cur) given both camera poses (seed 004 sec. 2).
// `out` is resized to the number of pairs; its capacity is reused.
// Bad matches are dropped first by the epipolar constraint x'^T F x = 0 with F
// predicted from the odometry poses and/or estimated by RANSAC (seed 004 sec. 2).
class IptClassifier {
 public:
  void classify(const CameraModel& cam, const CameraPose3D& ref, const CameraPose3D& cur,
                const std::vector<cv::Point2f>& refPx, const std::vector<cv::Point2f>& curPx,
                const IptClassifierParams& p, std::vector<ClassifiedFeature>& out);

 private:
  std::vector<Eigen::Vector2d> refN_, curN_;
  std::vector<cv::Point2f> refIdeal_, curIdeal_;
  std::vector<int> ransacIdx_;
  cv::Mat ransacMask_;
};

// Metres of floor covered by one pixel at normalised point xn (the larger of
// the two image directions), for a camera with focal length f_px; infinity
// where the ray misses the floor.
double floorMetresPerPixel(const CameraPose3D& pose, const Eigen::Vector2d& xn, double f_px);

}  // namespace sightline::features
