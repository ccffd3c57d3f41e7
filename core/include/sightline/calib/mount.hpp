#pragma once
// The camera's mount on the robot from a chessboard lying flat on the floor at
// a known place: the board's corners have known robot-frame floor positions,
// so one planar PnP gives the camera pose in the robot frame, from which the
// mount (height, pitch, roll, yaw, x, y; CameraModel's convention) follows.
//
// Placement: the board's centre at (centre_x_m, centre_y_m); with yaw 0 its
// long side (the direction with more inner corners) along the robot's y axis,
// `yaw_deg` turning it counter-clockwise. A chessboard looks the same turned
// by 180 degrees, so each corner has two candidate floor positions; of the two
// poses the one whose camera is nearer the robot origin is taken (a camera on
// the robot is close to it, its 180-degree twin is on the far side of the
// board). Labellings that would put the camera under the floor are refused.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/calib/board.hpp"
#include "sightline/geometry/camera_model.hpp"

namespace sightline::calib {

struct BoardPlacement {
  double centre_x_m = 0.5, centre_y_m = 0.0, yaw_deg = 0.0;
};

// Robot-frame floor positions (z = 0) of the board's corners in OpenCV's
// order. `labelling` 0..3: the four ways the detected order can lie on the
// floor (0 and 3 are the 180-degree twins; 1 and 2 mirrored).
std::vector<cv::Point3f> boardCornersOnFloor(const BoardSpec& board, const BoardPlacement& place, int labelling = 0);

struct MountResult {
  Mount mount;
  double rms_px = 0;  // reprojection error of all corners of all views
  int views = 0;
};

// `views`: the corners found in each image (same placement, same camera).
// False and a message naming the problem otherwise.
bool calibrateMount(const CameraModel& camera, const BoardSpec& board, const BoardPlacement& place,
                    const std::vector<std::vector<cv::Point2f>>& views, MountResult& out, std::string& error);

// Mount angles and position from a camera pose in the robot frame (rotation
// taking camera vectors into the robot frame, optical centre).
Mount mountFromPose(const cv::Matx33d& robotFromCamera, const cv::Vec3d& position);

}  // namespace sightline::calib
