#include "sightline/geometry/four_spot_ground.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "sightline/common/shared_slot.hpp"

namespace sightline {

FourSpotCalibration idealFourSpotCalibration(const CameraModel& cam) {
  const AnalyticGroundModel analytic(cam);
  FourSpotCalibration c;
  c.width = cam.width;
  c.height = cam.height;
  const int rows[2] = {static_cast<int>(0.9 * cam.height), static_cast<int>(0.55 * cam.height)};
  for (int k = 0; k < 2; ++k) {
    const auto f = analytic.pixelToFloor(0.5 * cam.width, rows[k]);
    if (!f) throw std::invalid_argument("ground.model=four_spot: the camera does not see the floor at row " + std::to_string(rows[k]));
    for (int side = 0; side < 2; ++side) {
      const auto px = cam.projectRobot({f->x_m, side == 0 ? c.halfSpacing_m : -c.halfSpacing_m, 0.0});
      if (!px) throw std::invalid_argument("ground.model=four_spot: a reference spot is behind the camera");
      c.spots.px[side * 2 + k] = *px;
    }
  }
  return c;
}

FourSpotGroundModel::FourSpotGroundModel(const CameraModel& cam, const FourSpotCalibration& cal)
    : GroundModel(cam), cal_(cal) {
  if (cal.width != cam.width || cal.height != cam.height)
    throw std::invalid_argument("ground.model=four_spot: the spots were found in " + std::to_string(cal.width) + "x" +
                                std::to_string(cal.height) + " images but the camera is " + std::to_string(cam.width) +
                                "x" + std::to_string(cam.height));
  FourSpots und;
  for (int i = 0; i < 4; ++i) und.px[i] = undistortToPixel(cam, cal.spots.px[i]);
  std::string err;
  m_ = Mibdm::fromSpots(und, MibdmSetup::fromCamera(cam, cal.halfSpacing_m, -cam.mount.x_m), err);
  if (!m_) throw std::invalid_argument("ground.model=" + err);
  // The whole table from one batch undistortion.
  const int W = cam.width, H = cam.height;
  std::vector<cv::Point2d> px;
  px.reserve(static_cast<size_t>(W) * H);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) px.emplace_back(u, v);
  const std::vector<cv::Point2d> xn = cam.undistortPixels(px);
  std::vector<double> fx(px.size(), std::numeric_limits<double>::quiet_NaN()), fy(fx);
  for (size_t i = 0; i < px.size(); ++i) {
    const auto f = fromUndistorted(cam.fx * xn[i].x + cam.cx, cam.fy * xn[i].y + cam.cy);
    if (f) fx[i] = f->x_m, fy[i] = f->y_m;
  }
  buildTableFrom(std::move(fx), std::move(fy));
}

std::optional<FloorPoint> FourSpotGroundModel::fromUndistorted(double u, double v) const {
  const auto p = mibdmFloorPoint(*m_, u, v, cal_.rigY_m);
  if (!p) return std::nullopt;
  return FloorPoint{p->x(), p->y()};
}

std::optional<FloorPoint> FourSpotGroundModel::pixelToFloor(double u, double v) const {
  const Eigen::Vector2d p = undistortToPixel(camera(), {u, v});
  return fromUndistorted(p.x(), p.y());
}

std::optional<Eigen::Vector2d> FourSpotGroundModel::floorToPixel(double x_m, double y_m) const {
  // distance(v) grows as v goes up toward the vanishing row: bisect for the row.
  const CameraModel& cam = camera();
  double lo = std::max(m_->vanishingRow() + 1e-3, -10.0 * cam.height), hi = 10.0 * cam.height;
  if (!(m_->distance(hi) < x_m)) return std::nullopt;  // nearer than the bottom of the extended image
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (m_->distance(mid) > x_m ? lo : hi) = mid;
  }
  const double v = 0.5 * (lo + hi);
  const double dcp = cal_.rigY_m + m_->setup().halfSpacing_m - y_m;  // eq 11 solved for the column
  const double u = m_->leftX(v) + dcp / (2 * m_->setup().halfSpacing_m) * m_->nqp(v);
  if (!cam.hasDistortion()) return Eigen::Vector2d(u, v);
  return cam.distortNormalized({(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy});
}

namespace {
SharedSlot<FourSpotCalibration>& calSlot() {
  static SharedSlot<FourSpotCalibration> slot;
  return slot;
}
}  // namespace

void setFourSpotCalibration(std::shared_ptr<const FourSpotCalibration> cal) { calSlot().set(std::move(cal)); }
std::shared_ptr<const FourSpotCalibration> fourSpotCalibration() { return calSlot().get(); }

}  // namespace sightline
