#include "sightline/pipeline/undistort_stage.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace sightline {

namespace {
const BoolParam kUndistortEnabled{"undistort.enabled"};

bool sameLens(const CameraModel& a, const CameraModel& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx &&
         a.cy == b.cy && a.dist == b.dist;
}

// A ground model measured on the lens's pixels (Clarke's table, Li's spots)
// answering for undistorted pixels: each is first moved to where the lens put it.
class RedistortedGround final : public GroundModel {
 public:
  RedistortedGround(const CameraModel& undistorted, const GroundModel& raw)
      : GroundModel(undistorted), raw_(raw), lens_(raw.camera()) {
    buildTable();
  }
  std::string kind() const override { return raw_.kind(); }
  std::optional<FloorPoint> pixelToFloor(double u, double v) const override {
    const CameraModel& c = camera();
    const Eigen::Vector2d px = lens_.distortNormalized({(u - c.cx) / c.fx, (v - c.cy) / c.fy});
    if (px.x() < -0.5 || px.y() < -0.5 || px.x() > c.width - 0.5 || px.y() > c.height - 0.5) return std::nullopt;
    return raw_.pixelToFloor(px.x(), px.y());
  }
  std::optional<Eigen::Vector2d> floorToPixel(double x_m, double y_m) const override {
    const auto px = raw_.floorToPixel(x_m, y_m);
    if (!px) return std::nullopt;
    const Eigen::Vector2d n = lens_.undistortPixel(*px);
    const CameraModel& c = camera();
    return Eigen::Vector2d(c.fx * n.x() + c.cx, c.fy * n.y() + c.cy);
  }

 private:
  const GroundModel& raw_;  // owned by the pipeline, which resets this stage when it replaces it
  CameraModel lens_;
};
}  // namespace

std::vector<ParamSpec> undistortParams() {
  return {{"undistort.enabled", "Undistort frames", "", ParamType::Bool, 0, 0, 1, 1,
           "Remove the lens distortion of the camera file from each frame before the detectors (Li et al.'s "
           "straight-line methods need straight edges); the ground model then works on undistorted pixels. Off: "
           "frames are used as captured.",
           "Ground model", {}}};
}

CameraModel undistortedCamera(const CameraModel& camera) {
  CameraModel c = camera;
  c.dist = {0, 0, 0, 0, 0};
  return c;
}

bool UndistortStage::enabled(const ParamValues& params) {
  const ParamTable* t = params.table();
  return t && t->find(kUndistortEnabled.key()) && params.get(kUndistortEnabled);
}

Frame UndistortStage::apply(const Frame& frame, const CameraModel& camera) {
  if (!camera.hasDistortion()) return frame;
  if (!haveMaps_ || !sameLens(camera, mapsFor_)) {
    const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
    const cv::Vec<double, 5> D(camera.dist[0], camera.dist[1], camera.dist[2], camera.dist[3], camera.dist[4]);
    cv::initUndistortRectifyMap(K, D, cv::noArray(), K, {camera.width, camera.height}, CV_16SC2, map1_, map2_);
    mapsFor_ = camera;
    haveMaps_ = true;
  }
  Frame out = frame;
  out.image = cv::Mat();  // a new buffer: the input may still be shown elsewhere
  // Edge pixels repeated where the lens saw nothing (pincushion): no false black edges.
  cv::remap(frame.image, out.image, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

const GroundModel& UndistortStage::ground(const GroundModel& raw) const {
  if (!raw.camera().hasDistortion()) return raw;
  if (!ground_ || groundFor_ != raw.id()) {
    const CameraModel cam = undistortedCamera(raw.camera());
    if (raw.kind() == "analytic") ground_ = makeGroundModel(cam, std::string("analytic"));
    else ground_ = std::make_unique<RedistortedGround>(cam, raw);
    groundFor_ = raw.id();
  }
  return *ground_;
}

void UndistortStage::reset() {
  haveMaps_ = false;
  map1_.release();
  map2_.release();
  ground_.reset();
  groundFor_ = 0;
}

}  // namespace sightline
