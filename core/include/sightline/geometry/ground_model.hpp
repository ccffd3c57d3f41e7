#pragma once
// Pixel <-> floor point in the robot frame. Implementations are
// interchangeable (analytic from the camera model; later a floor-board
// homography, Clarke's lookup table, Li's four-spot MIBDM).
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "sightline/geometry/camera_model.hpp"

namespace sightline {

struct FloorPoint {
  double x_m = 0, y_m = 0;
  double range_m() const { return std::hypot(x_m, y_m); }
  double bearing_rad() const { return std::atan2(y_m, x_m); }
};

class GroundModel {
 public:
  virtual ~GroundModel() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // Floor point seen at pixel (u, v); nullopt if the ray does not meet the floor
  // in front of the camera (at or above the horizon).
  virtual std::optional<FloorPoint> pixelToFloor(double u, double v) const = 0;
  // Pixel at which floor point (x, y) appears; nullopt if behind the camera.
  virtual std::optional<Eigen::Vector2d> floorToPixel(double x_m, double y_m) const = 0;
};

// Exact model from intrinsics, distortion and mount. Precomputes per-pixel
// floor coordinates so lookups in the pipeline are a table read.
class AnalyticGroundModel final : public GroundModel {
 public:
  explicit AnalyticGroundModel(const CameraModel& cam);
  int width() const override { return cam_.width; }
  int height() const override { return cam_.height; }
  std::optional<FloorPoint> pixelToFloor(double u, double v) const override;
  std::optional<Eigen::Vector2d> floorToPixel(double x_m, double y_m) const override;

  const CameraModel& camera() const { return cam_; }
  // Table lookup at integer pixel centres (u, v); NaN where no floor.
  FloorPoint floorAtPixel(int u, int v) const {
    const size_t i = static_cast<size_t>(v) * cam_.width + u;
    return {floorX_[i], floorY_[i]};
  }
  bool seesFloor(int u, int v) const { return !std::isnan(floorX_[static_cast<size_t>(v) * cam_.width + u]); }
  // For each column, the first row (from the top) whose pixel sees the floor
  // (rows below it all do); height() if none. Rows above it are "above the horizon".
  const std::vector<int>& horizonRow() const { return horizonRow_; }

 private:
  CameraModel cam_;
  std::vector<double> floorX_, floorY_;
  std::vector<int> horizonRow_;
};

}  // namespace sightline
