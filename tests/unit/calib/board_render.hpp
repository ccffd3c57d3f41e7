#pragma once
// Test support: renders a chessboard as a camera model sees it, by casting
// each (super-sampled) pixel's ray onto the board plane — distortion included,
// anti-aliased by averaging 3x3 samples per pixel. A white margin of one square
// surrounds the pattern (the detector needs it); elsewhere mid grey.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/calib/board.hpp"
#include "sightline/geometry/camera_model.hpp"

namespace sightline::calib::test {

class BoardRenderer {
 public:
  explicit BoardRenderer(const CameraModel& cam, int supersample = 3);
  // Board points (object points, metres) map into the camera frame as R * p + t.
  cv::Mat render(const BoardSpec& board, const Eigen::Matrix3d& R_cam_board, const Eigen::Vector3d& t_cam_board) const;
  // A flat picture of the board (drawBoard: a square is `px_per_square`
  // texels, a one-square white margin) mapped onto the board plane and cast
  // the same way, sampled bilinearly: how a ChArUco board is rendered.
  cv::Mat renderPicture(const BoardSpec& board, const cv::Mat& picture, int px_per_square,
                        const Eigen::Matrix3d& R_cam_board, const Eigen::Vector3d& t_cam_board) const;
  // The board flat on the floor: robot-frame point = R_robot_board * p + t_robot_board.
  cv::Mat renderOnFloor(const BoardSpec& board, const Eigen::Matrix3d& R_robot_board,
                        const Eigen::Vector3d& t_robot_board) const;

 private:
  CameraModel cam_;
  int ss_;
  std::vector<cv::Point2d> rays_;  // normalised camera-frame rays of the super-sampled grid
};

// The distorted 640x480 camera the intrinsics tests calibrate against.
CameraModel intrinsicsTestCamera();

// Board pose: tilted by (ax, ay) degrees about the camera's x and y axes, its
// centre at (cx, cy, z) metres in the camera frame.
struct BoardPose {
  double ax_deg, ay_deg, cx_m, cy_m, z_m;
};
// Twelve views that cover the image, sizes and tilts (what a calibration needs).
const std::vector<BoardPose>& calibrationPoses();
// The board, centred on the pose's centre, as `r`'s camera sees it (a
// ChArUco board through drawBoard and renderPicture).
cv::Mat renderPose(const BoardRenderer& r, const BoardSpec& b, const BoardPose& p);

}  // namespace sightline::calib::test
