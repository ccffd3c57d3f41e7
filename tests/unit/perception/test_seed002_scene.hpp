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

// Robot-frame rays of every pixel, computed once per camera (the iterative
// undistortion is the expensive part of rendering).
inline const std::vector<Eigen::Vector3d>& raysOf(const CameraModel& cam) {
  static CameraModel cached;
  static std::vector<Eigen::Vector3d> rays;
  if (rays.empty() || !(cached == cam)) {
    cached = cam;
    rays.resize(static_cast<size_t>(cam.width) * static_cast<size_t>(cam.height));
    for (int v = 0; v < cam.height; ++v)
      for (int u = 0; u < cam.width; ++u)
        rays[static_cast<size_t>(v * cam.width + u)] = cam.rayInRobot({static_cast<double>(u), static_cast<double>(v)});
  }
  return rays;
}

constexpr uchar kLabelFloor = 0, kLabelBackground = 100, kLabelBox = 255;

// Point-sampled BGR (float) and label image (kLabel*) from robot pose `pose`.
inline void renderSamples(const Scene& sc, const CameraModel& cam, const Pose2D& pose, cv::Mat3f& img,
                          cv::Mat1b& label) {
  img.create(cam.height, cam.width);
  label.create(cam.height, cam.width);
  const auto& rays = raysOf(cam);
  const Eigen::Vector3d c = cam.positionInRobot();
  const double cs = std::cos(pose.theta_rad), sn = std::sin(pose.theta_rad);
  const Eigen::Vector3d o(pose.x_m + cs * c.x() - sn * c.y(), pose.y_m + sn * c.x() + cs * c.y(), c.z());
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d& rr = rays[static_cast<size_t>(v * cam.width + u)];
      const Eigen::Vector3d d(cs * rr.x() - sn * rr.y(), sn * rr.x() + cs * rr.y(), rr.z());
      double tBest = 1e9;
      cv::Vec3d col(200, 200, 200);  // background (far wall)
      uchar lab = kLabelBackground;
      if (d.z() < -1e-9) {
        const double t = -o.z() / d.z();
        if (t < tBest && t < 30) {
          tBest = t;
          col = sc.floor.at(o.x() + t * d.x(), o.y() + t * d.y());
          lab = kLabelFloor;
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
        lab = kLabelBox;
        const Eigen::Vector3d p = o + t0 * d;
        const double shade = axis == 2 ? 1.0 : axis == 0 ? 0.92 : 0.85;
        // A floor-like box wears the floor texture (its faces map to floor coordinates).
        col = b.floorLike ? sc.floor.at(p.x() + (axis == 0 ? p.z() : 0), p.y() + (axis == 1 ? p.z() : 0))
                          : b.colour * shade;
      }
      img(v, u) = cv::Vec3f(static_cast<float>(col[0]), static_cast<float>(col[1]), static_cast<float>(col[2]));
      label(v, u) = lab;
    }
}

// A camera image: 2x2 supersampled (a real sensor integrates over the pixel;
// point sampling aliases thin grout lines), plus Gaussian sensor noise.
inline void render(const Scene& sc, const CameraModel& cam, const Pose2D& pose, cv::Mat3b& img, cv::Mat1b& label,
                   double noise = 1.5, int seed = 1) {
  CameraModel hi = cam;
  hi.width *= 2;
  hi.height *= 2;
  hi.fx *= 2;
  hi.fy *= 2;
  hi.cx = 2 * cam.cx + 0.5;
  hi.cy = 2 * cam.cy + 0.5;
  cv::Mat3f samples, small;
  cv::Mat1b labHi;
  renderSamples(sc, hi, pose, samples, labHi);
  cv::resize(samples, small, cv::Size(cam.width, cam.height), 0, 0, cv::INTER_AREA);
  cv::resize(labHi, label, cv::Size(cam.width, cam.height), 0, 0, cv::INTER_NEAREST);
  if (noise > 0) {
    cv::Mat3f n(small.size());
    cv::RNG rng(static_cast<uint64_t>(seed));
    rng.fill(n, cv::RNG::NORMAL, 0, noise);
    small += n;
  }
  small.convertTo(img, CV_8UC3);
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
