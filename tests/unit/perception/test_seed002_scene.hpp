#pragma once
// A tiny ray caster for the seed 002 tests: a textured floor (tiles with grout
// and an optional painted shadow) and axis-aligned boxes, seen by a
// CameraModel (with its distortion) from an exact robot pose. test_perception
// does not link the simulator, so the tests make their own frames.
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/common/types.hpp"
#include "sightline/geometry/camera_model.hpp"

namespace sightline::test2f {

inline double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Floor colour at world point (x, y): 0.1 m tiles, 8 mm soft grout, a faint
// low-frequency tint and, if `shadow`, a soft dark ellipse painted on the floor.
struct FloorTexture {
  bool grout = true;
  bool shadow = false;
  cv::Point2d shadowCentre{0.7, 0.05};
  cv::Vec3d base{120, 135, 150};
  cv::Vec3d at(double x, double y) const {
    double k = 1.0 + 0.04 * std::sin(7.0 * x + 1.0) * std::cos(5.0 * y);
    if (grout) {
      auto lineDist = [](double t) { const double f = t / 0.1 - std::floor(t / 0.1); return 0.1 * std::min(f, 1 - f); };
      const double d = std::min(lineDist(x), lineDist(y));
      k *= 1.0 - 0.35 * (1.0 - smoothstep(0.003, 0.007, d));
    }
    if (shadow) {
      const double ex = (x - shadowCentre.x) / 0.18, ey = (y - shadowCentre.y) / 0.10;
      k *= 1.0 - 0.45 * (1.0 - smoothstep(0.7, 1.0, std::sqrt(ex * ex + ey * ey)));
    }
    return base * k;
  }
};

struct BoxObj {
  cv::Point3d lo, hi;       // world, axis-aligned
  bool floorLike = false;   // painted with the floor's own texture (camouflage)
  cv::Vec3d colour{40, 60, 200};
};

struct Scene {
  FloorTexture floor;
  std::vector<BoxObj> boxes;
};

// Renders BGR and a label mask (255 = obstacle pixel) from robot pose `pose`.
inline void render(const Scene& sc, const CameraModel& cam, const Pose2D& pose, cv::Mat3b& img, cv::Mat1b& label,
                   double noise = 1.5, int seed = 1) {
  img.create(cam.height, cam.width);
  label.create(cam.height, cam.width);
  const Eigen::Vector3d c = cam.positionInRobot();
  const double cs = std::cos(pose.theta_rad), sn = std::sin(pose.theta_rad);
  const Eigen::Vector3d o(pose.x_m + cs * c.x() - sn * c.y(), pose.y_m + sn * c.x() + cs * c.y(), c.z());
  cv::RNG rng(static_cast<uint64_t>(seed));
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d rr = cam.rayInRobot({static_cast<double>(u), static_cast<double>(v)});
      const Eigen::Vector3d d(cs * rr.x() - sn * rr.y(), sn * rr.x() + cs * rr.y(), rr.z());
      double tBest = 1e9;
      cv::Vec3d col(200, 200, 200);  // background (far wall)
      bool obstacle = true;
      if (d.z() < -1e-9) {
        const double t = -o.z() / d.z();
        if (t < tBest && t < 30) {
          tBest = t;
          col = sc.floor.at(o.x() + t * d.x(), o.y() + t * d.y());
          obstacle = false;
        }
      }
      for (const auto& b : sc.boxes) {
        double t0 = 0, t1 = 1e9;
        int axis = -1;
        const double lo[3] = {b.lo.x, b.lo.y, b.lo.z}, hi[3] = {b.hi.x, b.hi.y, b.hi.z};
        bool miss = false;
        for (int a = 0; a < 3 && !miss; ++a) {
          if (std::abs(d[a]) < 1e-12) {
            if (o[a] < lo[a] || o[a] > hi[a]) miss = true;
            continue;
          }
          double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
          if (ta > tb) std::swap(ta, tb);
          if (ta > t0) { t0 = ta; axis = a; }
          t1 = std::min(t1, tb);
          if (t0 > t1) miss = true;
        }
        if (miss || t0 <= 0 || t0 >= tBest) continue;
        tBest = t0;
        obstacle = true;
        const Eigen::Vector3d p = o + t0 * d;
        const double shade = axis == 2 ? 1.0 : axis == 0 ? 0.92 : 0.85;
        // A floor-like box wears the floor texture (its faces map to floor coordinates).
        col = b.floorLike ? sc.floor.at(p.x() + (axis == 0 ? p.z() : 0), p.y() + (axis == 1 ? p.z() : 0))
                          : b.colour * shade;
      }
      for (int k = 0; k < 3; ++k)
        img(v, u)[k] = cv::saturate_cast<uchar>(col[k] + (noise > 0 ? rng.gaussian(noise) : 0.0));
      label(v, u) = obstacle ? 255 : 0;
    }
}

inline CameraModel camera(int w = 320, int h = 240, bool distortion = true) {
  Mount m;
  m.height_m = 0.20;
  m.pitch_deg = 22;
  m.x_m = 0.08;
  CameraModel cam = CameraModel::withFov(w, h, 70.0, m);
  if (distortion) cam.dist = {-0.05, 0, 0, 0, 0};
  return cam;
}

}  // namespace sightline::test2f
