#pragma once
// Pinhole camera with OpenCV's 5-coefficient plumb_bob distortion, image size,
// and its mount on the robot.
//
// Robot frame: origin on the floor under the robot centre, x forward, y left,
// z up. Camera frame (OpenCV): x along image columns, y along rows, z optical
// axis. With zero mount angles the optical axis looks along +x, columns grow
// toward -y and rows toward -z. Pitch tilts the axis down (positive = looking
// down), yaw turns it left, roll turns about the optical axis.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/types.hpp>

namespace sightline {

struct Mount {
  double height_m = 0.10;
  double pitch_deg = 20.0;
  double roll_deg = 0.0;
  double yaw_deg = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  bool operator==(const Mount&) const = default;
};

struct CameraModel {
  std::string name = "sightline_camera";
  int width = 640;
  int height = 480;
  double fx = 500, fy = 500, cx = 319.5, cy = 239.5;
  std::array<double, 5> dist{0, 0, 0, 0, 0};  // k1 k2 p1 p2 k3
  Mount mount;

  bool operator==(const CameraModel&) const = default;

  // A default camera of the given size with the given horizontal field of view.
  static CameraModel withFov(int width, int height, double hfov_deg, Mount mount = {});

  // Rotation taking camera-frame vectors into the robot frame.
  Eigen::Matrix3d robotFromCamera() const;
  // Camera optical centre in the robot frame.
  Eigen::Vector3d positionInRobot() const;

  // Normalised (undistorted) image point -> distorted pixel.
  Eigen::Vector2d distortNormalized(const Eigen::Vector2d& xn) const;
  // Pixel -> undistorted normalised point (cv::undistortPoints, 20 iterations).
  Eigen::Vector2d undistortPixel(const Eigen::Vector2d& px) const;
  // The same for many pixels in one call.
  std::vector<cv::Point2d> undistortPixels(const std::vector<cv::Point2d>& px) const;

  // Camera-frame point -> pixel (with distortion); nullopt behind the camera.
  std::optional<Eigen::Vector2d> projectCamera(const Eigen::Vector3d& pc) const;
  // Robot-frame point -> pixel.
  std::optional<Eigen::Vector2d> projectRobot(const Eigen::Vector3d& pr) const;
  // Unit ray through pixel, in the robot frame.
  Eigen::Vector3d rayInRobot(const Eigen::Vector2d& px) const;

  bool hasDistortion() const;
};

// Robot-frame points -> pixels for one camera with the mount rotation computed
// once (CameraModel::projectRobot builds it per call): for loops over many points.
// Holds a pointer to the camera, which must outlive it.
class RobotProjector {
 public:
  explicit RobotProjector(const CameraModel& cam)
      : cam_(&cam), cameraFromRobot_(cam.robotFromCamera().transpose()), position_(cam.positionInRobot()) {}
  std::optional<Eigen::Vector2d> operator()(const Eigen::Vector3d& pr) const {
    return cam_->projectCamera(cameraFromRobot_ * (pr - position_));
  }

 private:
  const CameraModel* cam_;
  Eigen::Matrix3d cameraFromRobot_;
  Eigen::Vector3d position_;
};

// ROS camera_info YAML plus a `mount:` map. Errors name the offending field.
struct CameraFileResult {
  std::optional<CameraModel> camera;
  std::string error;
};
CameraFileResult readCameraFile(const std::string& path);
CameraFileResult parseCameraYaml(const std::string& text);
std::string cameraToYaml(const CameraModel& cam);
std::string writeCameraFile(const std::string& path, const CameraModel& cam);  // error or ""

}  // namespace sightline
