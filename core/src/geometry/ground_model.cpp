#include "sightline/geometry/ground_model.hpp"

#include <limits>

namespace sightline {

AnalyticGroundModel::AnalyticGroundModel(const CameraModel& cam) : cam_(cam) {
  const size_t n = static_cast<size_t>(cam.width) * cam.height;
  floorX_.assign(n, std::numeric_limits<double>::quiet_NaN());
  floorY_.assign(n, std::numeric_limits<double>::quiet_NaN());
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      if (auto f = pixelToFloor(u, v)) {
        floorX_[static_cast<size_t>(v) * cam.width + u] = f->x_m;
        floorY_[static_cast<size_t>(v) * cam.width + u] = f->y_m;
      }
    }
  horizonRow_.assign(cam.width, cam.height);
  for (int u = 0; u < cam.width; ++u) {
    int v = cam.height - 1;
    while (v >= 0 && seesFloor(u, v)) --v;
    horizonRow_[u] = v + 1;
  }
}

std::optional<FloorPoint> AnalyticGroundModel::pixelToFloor(double u, double v) const {
  const Eigen::Vector3d ray = cam_.rayInRobot({u, v});
  const Eigen::Vector3d c = cam_.positionInRobot();
  // Rays closer than ~0.06 deg to horizontal are treated as not meeting the floor.
  if (ray.z() > -1e-3) return std::nullopt;
  const double t = -c.z() / ray.z();
  return FloorPoint{c.x() + t * ray.x(), c.y() + t * ray.y()};
}

std::optional<Eigen::Vector2d> AnalyticGroundModel::floorToPixel(double x_m, double y_m) const {
  return cam_.projectRobot({x_m, y_m, 0.0});
}

}  // namespace sightline
