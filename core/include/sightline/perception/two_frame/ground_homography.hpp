#pragma once
// Ground-plane homography between two frames from odometry and the camera
// mount (seed 002 §III-B, eqs. 5-8): H = M [r1 r2 T] M^-1, where M maps a floor
// point (X, Y, 1) in the robot frame to the undistorted pixel and [r1 r2 T] is
// the planar motion of the robot between the two frames (eq. 6).
//
// All pixels here are UNDISTORTED pixels of the pinhole camera with the
// camera's own K (fx, fy, cx, cy); lens distortion is removed once per frame
// with maps built once per camera (UndistortMaps).
#include <optional>

#include <opencv2/core.hpp>

#include "sightline/common/types.hpp"
#include "sightline/geometry/camera_model.hpp"

namespace sightline::two_frame {

// M of seed 002 eq. 5: robot-frame floor point (X, Y, 1) -> homogeneous
// undistorted pixel, M = K [a1 a2 -R^T c] with R = robotFromCamera, c the
// camera centre in the robot frame, a1, a2 the first two columns of R^T.
cv::Matx33d floorToPixelMatrix(const CameraModel& cam);

// [r1 r2 T] of seed 002 eq. 6: floor point in the robot frame at `from` ->
// the same point in the robot frame at `to` (poses in one odometry frame).
cv::Matx33d planarMotion(const Pose2D& from, const Pose2D& to);

// H of seed 002 eq. 8 for a floor point: undistorted pixel in the reference
// frame (robot at `ref`) -> undistorted pixel in the current frame (robot at
// `cur`). Normalised so that H(2,2) = 1 when possible.
cv::Matx33d groundHomography(const CameraModel& cam, const Pose2D& ref, const Pose2D& cur);

// The epipole in the current (undistorted) image: the reference camera centre
// projected into the current camera, homogeneous (z may be 0 or negative: the
// epipole at infinity or behind the camera). Parallax of points off the floor
// after warping by H is along the line through the epipole (seed 002 §III-D).
cv::Vec3d epipoleInCurrent(const CameraModel& cam, const Pose2D& ref, const Pose2D& cur);

// Unit direction of the epipolar line through pixel (u, v) of the current
// image given the homogeneous epipole e; (1, 0) if undefined.
cv::Vec2f epipolarDirection(const cv::Vec3d& e, double u, double v);

// Applies a homography to a pixel; nullopt when the point maps to infinity.
std::optional<cv::Point2d> applyHomography(const cv::Matx33d& h, const cv::Point2d& p);

// Pixel scaling between the camera's pixels and a working image `scale` times
// its size (pixel centres at integers in both): u_w = scale (u + 0.5) - 0.5.
cv::Matx33d scaleMatrix(double scale);

// Maps of one camera and working scale, built once (rebuilt only when the
// camera or the scale changes), never per pixel per frame:
// `toWorking` remaps a camera frame to the undistorted pinhole image (same K)
// at the working scale; `toCamera` remaps an image in undistorted working
// pixels back onto the camera's own (distorted, full-size) pixel grid.
class UndistortMaps {
 public:
  // True when the maps were rebuilt (another camera or scale than before).
  bool update(const CameraModel& cam, double scale);
  bool identity() const { return identity_; }
  double scale() const { return scale_; }
  cv::Size workingSize() const { return working_; }
  void toWorking(const cv::Mat& in, cv::Mat& out) const;                   // bilinear
  void toCamera(const cv::Mat& in, cv::Mat& out, int interpolation) const;
  // The same for the camera pixels that see the working region `roi` only:
  // `out` is made camera-sized, the returned rectangle of it is written (the
  // rest is left as it was); empty when roi is.
  cv::Rect toCamera(const cv::Mat& in, cv::Mat& out, int interpolation, const cv::Rect& roi) const;

 private:
  std::optional<CameraModel> cam_;
  double scale_ = 1.0;
  bool identity_ = true;  // no distortion
  cv::Size working_, full_;
  cv::Mat toWorkX_, toWorkY_;  // fixed-point maps (CV_16SC2 + CV_16UC1)
  cv::Mat toCamX_, toCamY_;
};

}  // namespace sightline::two_frame
