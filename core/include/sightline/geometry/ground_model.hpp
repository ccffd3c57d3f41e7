#pragma once
// Pixel <-> floor point in the robot frame. Implementations are
// interchangeable (analytic from the camera model; later Clarke's lookup
// table and Li's four-spot MIBDM). Every implementation answers the per-pixel
// questions of the pipeline (floor point, range, bearing, "sees the floor",
// horizon row) from one table built once per camera, so perception, mapping,
// control and the panes take a `const GroundModel&` and never need to know
// which model it is.
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/common/params.hpp"
#include "sightline/geometry/camera_model.hpp"
#include "sightline/geometry/ground_lut.hpp"

namespace sightline {

struct FloorPoint {
  double x_m = 0, y_m = 0;
  double range_m() const { return std::hypot(x_m, y_m); }
  double bearing_rad() const { return std::atan2(y_m, x_m); }
};

class GroundModel {
 public:
  virtual ~GroundModel() = default;
  // The model's id as in the `ground.model` parameter ("analytic", ...).
  virtual std::string kind() const = 0;
  // Floor point seen at pixel (u, v); nullopt if the ray does not meet the floor
  // in front of the camera (at or above the horizon).
  virtual std::optional<FloorPoint> pixelToFloor(double u, double v) const = 0;
  // Pixel at which floor point (x, y) appears; nullopt if behind the camera.
  virtual std::optional<Eigen::Vector2d> floorToPixel(double x_m, double y_m) const = 0;

  // Unique per instance (never reused): caches of derived tables key on it.
  std::uint64_t id() const { return id_; }
  // The camera the table was built for (size, intrinsics, mount). Filters that
  // need where a point above the floor appears project through it.
  const CameraModel& camera() const { return cam_; }
  int width() const { return cam_.width; }
  int height() const { return cam_.height; }

  // Table lookups at integer pixel centres (u, v) — no bounds check.
  // Floor point; NaN coordinates where the pixel does not see the floor.
  FloorPoint floorAtPixel(int u, int v) const {
    const size_t i = index(u, v);
    return {floorX_[i], floorY_[i]};
  }
  bool seesFloor(int u, int v) const { return valid_(v, u) != 0; }
  // Range and bearing of the pixel's floor point; NaN where no floor.
  float rangeAtPixel(int u, int v) const { return range_[index(u, v)]; }
  float bearingAtPixel(int u, int v) const { return bearing_[index(u, v)]; }
  // 8U, 255 where the pixel sees the floor.
  const cv::Mat1b& floorVisible() const { return valid_; }
  // For each column, the first row (from the top) whose pixel sees the floor
  // (rows below it all do); height() if none. Rows above it are "above the horizon".
  const std::vector<int>& horizonRow() const { return horizonRow_; }

 protected:
  explicit GroundModel(const CameraModel& cam);
  // Fills the per-pixel table from pixelToFloor. Every implementation calls it
  // at the end of its constructor (a virtual call is not possible from here).
  void buildTable();
  // For implementations that can fill the floor coordinates faster than one
  // pixelToFloor call per pixel: set floor x/y (NaN = no floor) row-major,
  // then derive the rest of the table.
  void buildTableFrom(std::vector<double> floorX, std::vector<double> floorY);

 private:
  size_t index(int u, int v) const { return static_cast<size_t>(v) * cam_.width + u; }
  CameraModel cam_;
  std::uint64_t id_;
  std::vector<double> floorX_, floorY_;
  std::vector<float> range_, bearing_;
  cv::Mat1b valid_;
  std::vector<int> horizonRow_;
};

// Exact model from intrinsics, distortion and mount: each pixel's ray
// (undistorted by cv::undistortPoints) meets the plane z = 0.
class AnalyticGroundModel final : public GroundModel {
 public:
  explicit AnalyticGroundModel(const CameraModel& cam);
  std::string kind() const override { return "analytic"; }
  std::optional<FloorPoint> pixelToFloor(double u, double v) const override;
  std::optional<Eigen::Vector2d> floorToPixel(double x_m, double y_m) const override;
};

// Clarke's direct lookup table (seed 003 ch. 4; GroundLut): the floor point
// of a pixel is interpolated from the table, not computed from the camera. The
// camera is kept for what the table cannot answer (points above the floor).
// Throws std::invalid_argument when the table's image size is not the camera's.
class LutGroundModel final : public GroundModel {
 public:
  LutGroundModel(const CameraModel& cam, std::shared_ptr<const GroundLut> lut);
  std::string kind() const override { return "lut"; }
  std::optional<FloorPoint> pixelToFloor(double u, double v) const override;
  // Inverts the table (Gauss-Newton from the nearest node); nullopt where the
  // point is outside the table's valid area.
  std::optional<Eigen::Vector2d> floorToPixel(double x_m, double y_m) const override;
  const GroundLut& table() const { return *lut_; }

 private:
  std::shared_ptr<const GroundLut> lut_;
};

// The lookup table `ground.model = lut` builds from (sightline-cli's
// --ground-lut FILE sets it). One per process: a table belongs to one camera,
// and the parameter table has no file-valued keys. nullptr clears it.
void setGroundLut(std::shared_ptr<const GroundLut> lut);
std::shared_ptr<const GroundLut> groundLut();

// Parameters of the ground model ("ground.model").
std::vector<ParamSpec> groundParams();
// The ground model chosen by `ground.model` for this camera (analytic when the
// table has no such key). Throws std::invalid_argument for an unknown model,
// and for "lut" when no table is set (setGroundLut) or it is for another image size.
std::unique_ptr<GroundModel> makeGroundModel(const CameraModel& camera, const ParamValues& params);
std::unique_ptr<GroundModel> makeGroundModel(const CameraModel& camera, const std::string& kind = "analytic");

}  // namespace sightline
