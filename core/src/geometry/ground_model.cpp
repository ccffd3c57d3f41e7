#include "sightline/geometry/ground_model.hpp"

#include <atomic>
#include <limits>
#include <stdexcept>

namespace sightline {

GroundModel::GroundModel(const CameraModel& cam) : cam_(cam) {
  static std::atomic<std::uint64_t> next{1};
  id_ = next++;
}

void GroundModel::buildTable() {
  const int W = cam_.width, H = cam_.height;
  std::vector<double> fx(static_cast<size_t>(W) * H), fy(fx.size());
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const auto f = pixelToFloor(u, v);
      fx[index(u, v)] = f ? f->x_m : std::numeric_limits<double>::quiet_NaN();
      fy[index(u, v)] = f ? f->y_m : std::numeric_limits<double>::quiet_NaN();
    }
  buildTableFrom(std::move(fx), std::move(fy));
}

void GroundModel::buildTableFrom(std::vector<double> floorX, std::vector<double> floorY) {
  const int W = cam_.width, H = cam_.height;
  const size_t n = static_cast<size_t>(W) * H;
  if (floorX.size() != n || floorY.size() != n) throw std::invalid_argument("ground model: table size mismatch");
  floorX_ = std::move(floorX);
  floorY_ = std::move(floorY);
  range_.assign(n, std::numeric_limits<float>::quiet_NaN());
  bearing_.assign(n, std::numeric_limits<float>::quiet_NaN());
  valid_.create(H, W);
  for (int v = 0; v < H; ++v) {
    uchar* ok = valid_.ptr<uchar>(v);
    for (int u = 0; u < W; ++u) {
      const size_t i = index(u, v);
      ok[u] = std::isnan(floorX_[i]) ? 0 : 255;
      if (!ok[u]) continue;
      range_[i] = static_cast<float>(std::hypot(floorX_[i], floorY_[i]));
      bearing_[i] = static_cast<float>(std::atan2(floorY_[i], floorX_[i]));
    }
  }
  horizonRow_.assign(W, H);
  for (int u = 0; u < W; ++u) {
    int v = H - 1;
    while (v >= 0 && seesFloor(u, v)) --v;
    horizonRow_[u] = v + 1;
  }
}

AnalyticGroundModel::AnalyticGroundModel(const CameraModel& cam) : GroundModel(cam) {
  // All pixels at once: one cv::undistortPoints call instead of one per pixel.
  const int W = cam.width, H = cam.height;
  std::vector<cv::Point2d> px;
  px.reserve(static_cast<size_t>(W) * H);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) px.emplace_back(u, v);
  const std::vector<cv::Point2d> xn = cam.undistortPixels(px);
  const Eigen::Matrix3d R = cam.robotFromCamera();
  const Eigen::Vector3d c = cam.positionInRobot();
  std::vector<double> fx(px.size(), std::numeric_limits<double>::quiet_NaN()), fy(fx);
  for (size_t i = 0; i < px.size(); ++i) {
    const Eigen::Vector3d ray = (R * Eigen::Vector3d(xn[i].x, xn[i].y, 1.0)).normalized();
    // Rays closer than ~0.06 deg to horizontal are treated as not meeting the floor.
    if (ray.z() > -1e-3) continue;
    const double t = -c.z() / ray.z();
    fx[i] = c.x() + t * ray.x();
    fy[i] = c.y() + t * ray.y();
  }
  buildTableFrom(std::move(fx), std::move(fy));
}

std::optional<FloorPoint> AnalyticGroundModel::pixelToFloor(double u, double v) const {
  const Eigen::Vector3d ray = camera().rayInRobot({u, v});
  const Eigen::Vector3d c = camera().positionInRobot();
  // Rays closer than ~0.06 deg to horizontal are treated as not meeting the floor.
  if (ray.z() > -1e-3) return std::nullopt;
  const double t = -c.z() / ray.z();
  return FloorPoint{c.x() + t * ray.x(), c.y() + t * ray.y()};
}

std::optional<Eigen::Vector2d> AnalyticGroundModel::floorToPixel(double x_m, double y_m) const {
  return camera().projectRobot({x_m, y_m, 0.0});
}

std::vector<ParamSpec> groundParams() {
  return {{"ground.model", "Ground model", "", ParamType::Choice, 0, 0, 0, 1,
           "How a pixel maps to a floor point: \"analytic\" intersects each pixel's ray (intrinsics, distortion, "
           "mount) with the floor plane.",
           "Ground model", {"analytic"}}};
}

std::unique_ptr<GroundModel> makeGroundModel(const CameraModel& camera, const std::string& kind) {
  if (kind == "analytic" || kind.empty()) return std::make_unique<AnalyticGroundModel>(camera);
  throw std::invalid_argument("ground.model: unknown ground model '" + kind + "'");
}

std::unique_ptr<GroundModel> makeGroundModel(const CameraModel& camera, const ParamValues& params) {
  const ParamTable* t = params.table();
  if (!t || !t->find("ground.model")) return makeGroundModel(camera, std::string("analytic"));
  return makeGroundModel(camera, params.getChoice("ground.model"));
}

}  // namespace sightline
