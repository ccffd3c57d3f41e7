// Clarke (seed 003) ch. 8: virtual force field from the obstacle intensity
// image and the drive law built on it.
#include "sightline/control/force_field.hpp"

#include "sightline/control/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core/hal/intrin.hpp>

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kForceIntensityThreshold{"force.intensity_threshold"};
const DoubleParam kForceMinDistanceM{"force.min_distance_m"};


// Per-pixel force weights for one camera: w = -(cos th, sin th) / d^3 divided
// by the number of floor pixels, and the pixel's floor range (inf where none).
struct ForceTables {
  CameraModel camera;
  double minDistance = -1;
  cv::Mat1f wx, wy, range;
  bool valid = false;
};

const ForceTables& tablesFor(const GroundModel& ground, double minDistance) {
  thread_local ForceTables t;
  if (t.valid && t.minDistance == minDistance && t.camera == ground.camera()) return t;
  const int W = ground.width(), H = ground.height();
  t.wx.create(H, W);
  t.wy.create(H, W);
  t.range.create(H, W);
  size_t floorPixels = 0;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) floorPixels += ground.seesFloor(u, v);
  // Dividing by the floor pixel count makes the force independent of the image
  // resolution (a documented choice; Clarke sums over the 424x240 image).
  const double norm = floorPixels ? 1.0 / static_cast<double>(floorPixels) : 0.0;
  for (int v = 0; v < H; ++v) {
    float* wx = t.wx.ptr<float>(v);
    float* wy = t.wy.ptr<float>(v);
    float* r = t.range.ptr<float>(v);
    for (int u = 0; u < W; ++u) {
      if (!ground.seesFloor(u, v)) {
        wx[u] = wy[u] = 0;
        r[u] = std::numeric_limits<float>::infinity();
        continue;
      }
      const FloorPoint p = ground.floorAtPixel(u, v);
      const double d = std::max(p.range_m(), minDistance);  // eq. 8.2 distance map, clamped away from 0
      const double th = p.bearing_rad();                    // eq. 8.3 angle map
      const double mag = norm / (d * d * d);                // I / d^3 per unit intensity
      wx[u] = static_cast<float>(-std::cos(th) * mag);      // repulsive: away from the pixel
      wy[u] = static_cast<float>(-std::sin(th) * mag);
      const double range = p.range_m();
      r[u] = std::isnan(range) ? std::numeric_limits<float>::infinity() : static_cast<float>(range);
    }
  }
  t.camera = ground.camera();
  t.minDistance = minDistance;
  t.valid = true;
  return t;
}

}  // namespace

double ForceResult::magnitude() const { return std::hypot(fx, fy); }

ForceResult ForceField::resultant(const cv::Mat1f& intensity, const GroundModel& ground,
                                  const ParamValues& params) {
  ForceResult f;
  if (intensity.empty() || intensity.cols != ground.width() || intensity.rows != ground.height()) return f;
  const ForceTables& t = tablesFor(ground, params.get(kForceMinDistanceM));
  const float thr = static_cast<float>(params.get(kForceIntensityThreshold));
  // One pass over the image in 4-wide vectors: the two weighted sums (eq. 8.4)
  // and the nearest range at or above the threshold (the range table holds no
  // NaN, so the order of the minima does not matter). Float row sums go into
  // double totals.
  const cv::v_float32x4 vthr = cv::v_setall_f32(thr), inf = cv::v_setall_f32(std::numeric_limits<float>::infinity());
  cv::v_float32x4 vmin = inf;
  float nearest = std::numeric_limits<float>::infinity();
  double fx = 0, fy = 0;
  for (int v = 0; v < intensity.rows; ++v) {
    const float* i = intensity.ptr<float>(v);
    const float* r = t.range.ptr<float>(v);
    const float* wx = t.wx.ptr<float>(v);
    const float* wy = t.wy.ptr<float>(v);
    cv::v_float32x4 sx = cv::v_setzero_f32(), sy = cv::v_setzero_f32();
    int u = 0;
    for (; u + 4 <= intensity.cols; u += 4) {
      const cv::v_float32x4 iv = cv::v_load(i + u);
      sx = cv::v_muladd(iv, cv::v_load(wx + u), sx);
      sy = cv::v_muladd(iv, cv::v_load(wy + u), sy);
      vmin = cv::v_min(vmin, cv::v_select(iv >= vthr, cv::v_load(r + u), inf));
    }
    double rx = cv::v_reduce_sum(sx), ry = cv::v_reduce_sum(sy);
    for (; u < intensity.cols; ++u) {
      rx += static_cast<double>(i[u] * wx[u]);
      ry += static_cast<double>(i[u] * wy[u]);
      if (i[u] >= thr) nearest = std::min(nearest, r[u]);
    }
    fx += rx;
    fy += ry;
  }
  nearest = std::min(nearest, cv::v_reduce_min(vmin));
  f.fx = fx;
  f.fy = fy;
  f.nearestObstacle_m = std::isfinite(nearest) ? nearest : 0.0;
  return f;
}

std::vector<ParamSpec> forceFieldParams() {
  const std::string g = "Force field (Clarke ch. 8)";
  return {
      {"force.min_distance_m", "Minimum distance", "m", ParamType::Double, 0.05, 0.005, 1.0, 0.005,
       "Floor distances are clamped to at least this before I / d^3, so near pixels cannot blow up.", g, {}},
      {"force.intensity_threshold", "Obstacle intensity", "", ParamType::Double, 0.5, 0.01, 1.0, 0.01,
       "Pixels at or above this intensity count for the nearest-obstacle distance.", g, {}},
      {"force.cruise_speed_mps", "Cruise speed", "m/s", ParamType::Double, 0.5, 0.0, 1.0, 0.01,
       "Clarke's robot always tries to drive ahead at a fixed speed (the governor slows it near obstacles).", g, {}},
      {"force.map_gain", "Map steering gain", "rad/s per unit", ParamType::Double, 0.002, 0.0, 1.0, 0.001,
       "Turn rate per unit of the lateral force from the local map's obstacle cells (1/d^3 per cell "
       "within 1 m ahead of the robot's centre): obstacles that left the view still push.", g, {}},
      {"force.steer_gain", "Steering gain", "rad/s per unit", ParamType::Double, 0.5, 0.0, 10.0, 0.05,
       "Turn rate per unit of the force's lateral component (force in 1/m^3 per floor pixel).", g, {}},
      {"force.max_turn_radps", "Maximum turn rate", "rad/s", ParamType::Double, 1.0, 0.0, 5.0, 0.05,
       "Steering is clamped to this turn rate.", g, {}},
  };
}

// The force field's group comes in through its registry entry.
std::vector<ParamSpec> controlParams() { return plannerParams(); }

}  // namespace sightline
