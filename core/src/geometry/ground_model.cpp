#include "sightline/geometry/ground_model.hpp"

#include "sightline/common/shared_slot.hpp"

#include "sightline/geometry/four_spot_ground.hpp"

#include <algorithm>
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

LutGroundModel::LutGroundModel(const CameraModel& cam, std::shared_ptr<const GroundLut> lut)
    : GroundModel(cam), lut_(std::move(lut)) {
  if (!lut_) throw std::invalid_argument("ground.model=lut: no lookup table");
  if (lut_->imageWidth != cam.width || lut_->imageHeight != cam.height)
    throw std::invalid_argument("ground.model=lut: the lookup table is for " + std::to_string(lut_->imageWidth) + "x" +
                                std::to_string(lut_->imageHeight) + " images but the camera is " +
                                std::to_string(cam.width) + "x" + std::to_string(cam.height));
  buildTable();
}

std::optional<FloorPoint> LutGroundModel::pixelToFloor(double u, double v) const {
  const auto p = lut_->lookup(u, v);
  if (!p) return std::nullopt;
  return FloorPoint{p->x(), p->y()};
}

std::optional<Eigen::Vector2d> LutGroundModel::floorToPixel(double x_m, double y_m) const {
  const GroundLut& t = *lut_;
  // Start at the node nearest the floor point, then Gauss-Newton on the
  // interpolated map (its Jacobian by central differences).
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d px(0, 0);
  for (int j = 0; j < t.nodeRows; ++j)
    for (int i = 0; i < t.nodeCols; ++i) {
      if (!t.nodeValid(i, j)) continue;
      const size_t n = static_cast<size_t>(j) * t.nodeCols + i;
      const double d = std::hypot(t.x_m[n] - x_m, t.y_m[n] - y_m);
      if (d < best) {
        best = d;
        px = {std::min<double>(i * t.step_px, t.imageWidth - 1), std::min<double>(j * t.step_px, t.imageHeight - 1)};
      }
    }
  if (!std::isfinite(best)) return std::nullopt;
  const Eigen::Vector2d target(x_m, y_m);
  const double h = 0.25;
  for (int it = 0; it < 30; ++it) {
    const auto f = t.lookup(px.x(), px.y());
    if (!f) return std::nullopt;
    const Eigen::Vector2d r = *f - target;
    if (r.norm() < 1e-6) return px;
    const auto fu0 = t.lookup(px.x() - h, px.y()), fu1 = t.lookup(px.x() + h, px.y());
    const auto fv0 = t.lookup(px.x(), px.y() - h), fv1 = t.lookup(px.x(), px.y() + h);
    // At the table's edge, a one-sided difference.
    const Eigen::Vector2d du = ((fu1 ? *fu1 : *f) - (fu0 ? *fu0 : *f)) / ((fu1 ? h : 0) + (fu0 ? h : 0));
    const Eigen::Vector2d dv = ((fv1 ? *fv1 : *f) - (fv0 ? *fv0 : *f)) / ((fv1 ? h : 0) + (fv0 ? h : 0));
    Eigen::Matrix2d J;
    J << du, dv;
    if (!(std::abs(J.determinant()) > 1e-18)) return std::nullopt;
    Eigen::Vector2d step = J.inverse() * r;
    const double len = step.norm();
    if (len > 4 * t.step_px) step *= 4 * t.step_px / len;  // stay near the linearisation
    px -= step;
    px.x() = std::clamp(px.x(), 0.0, t.imageWidth - 1.0);
    px.y() = std::clamp(px.y(), 0.0, t.imageHeight - 1.0);
  }
  const auto f = t.lookup(px.x(), px.y());
  if (f && (*f - target).norm() < 1e-3) return px;
  return std::nullopt;
}

namespace {
SharedSlot<GroundLut>& lutSlot() {
  static SharedSlot<GroundLut> slot;
  return slot;
}
}  // namespace

void setGroundLut(std::shared_ptr<const GroundLut> lut) { lutSlot().set(std::move(lut)); }
std::shared_ptr<const GroundLut> groundLut() { return lutSlot().get(); }

std::vector<ParamSpec> groundParams() {
  return {{"ground.model", "Ground model", "", ParamType::Choice, 0, 0, 0, 1,
           "How a pixel maps to a floor point: \"analytic\" intersects each pixel's ray (intrinsics, distortion, "
           "mount) with the floor plane; \"lut\" interpolates Clarke's direct lookup table (seed 003 ch. 4) given "
           "with --ground-lut FILE (sightline-cli calibrate lut); \"four_spot\" is Li's MIBDM (seed 001): the "
           "floor from the two parallel lines of four laser spots, only in the lower 3/5 of the image.",
           "Ground model", {"analytic", "lut", "four_spot"}}};
}

std::unique_ptr<GroundModel> makeGroundModel(const CameraModel& camera, const std::string& kind) {
  if (kind == "analytic" || kind.empty()) return std::make_unique<AnalyticGroundModel>(camera);
  if (kind == "lut") {
    auto lut = groundLut();
    if (!lut) throw std::invalid_argument("ground.model=lut: no lookup table loaded (give --ground-lut FILE)");
    return std::make_unique<LutGroundModel>(camera, std::move(lut));
  }
  if (kind == "four_spot") {
    const auto cal = fourSpotCalibration();
    return std::make_unique<FourSpotGroundModel>(camera, cal ? *cal : idealFourSpotCalibration(camera));
  }
  throw std::invalid_argument("ground.model: unknown ground model '" + kind + "'");
}

std::unique_ptr<GroundModel> makeGroundModel(const CameraModel& camera, const ParamValues& params) {
  const ParamTable* t = params.table();
  if (!t || !t->find("ground.model")) return makeGroundModel(camera, std::string("analytic"));
  return makeGroundModel(camera, params.getChoice("ground.model"));
}

}  // namespace sightline
