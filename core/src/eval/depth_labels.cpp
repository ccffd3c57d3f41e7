#include "sightline/eval/depth_labels.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include <Eigen/Eigenvalues>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace sightline {
namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kMinDepth_m = 0.1, kMaxDepth_m = 12.0;

double validOrZero(double m) { return (m > kMinDepth_m && m < kMaxDepth_m && std::isfinite(m)) ? m : 0.0; }

// Least-squares plane through points (eigenvector of the smallest eigenvalue
// of the scatter matrix).
Plane planeThrough(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) s += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(s);
  Plane pl;
  pl.n = es.eigenvectors().col(0).normalized();
  pl.d = -pl.n.dot(c);
  return pl;
}

// The floor's own height above the fitted plane near each pixel. A structured-
// light depth camera's error is not only noise: its depth is distorted by a
// slowly varying few centimetres toward the image corners at 2-3 m (Kinect v1:
// the "depth distortion" of Herrera et al. 2012, Smisek et al. 2011), and real
// floors are not flat to a centimetre over metres, so the far floor of one
// corner can lie 3-7 cm off one plane that fits the rest (TUM: a smooth rise to
// the right, no step). The floor is measured against its neighbourhood instead:
// the mean distance of the pixels within `band` of the current offset, over a
// window about a fifth of the image wide, iterated so that the offset follows
// the floor from the plane's inliers outward. Obstacles stand out of it: a
// chair leg or a box's side leaves the floor by more than `band` within a few
// pixels, so it never joins the mean, and the offset is capped at kMaxOffset_m.
cv::Mat1f localFloorOffset(const cv::Mat1f& dist, const cv::Mat1b& valid, double band) {
  constexpr double kMaxOffset_m = 0.10;
  constexpr int kIterations = 6;
  const int win = std::max(3, (dist.cols / 5) | 1);
  cv::Mat1f offset(dist.size(), 0.0f), in, sum, count;
  for (int it = 0; it < kIterations; ++it) {
    in.create(dist.size());
    cv::Mat1f w(dist.size(), 0.0f);
    for (int v = 0; v < dist.rows; ++v)
      for (int u = 0; u < dist.cols; ++u) {
        const bool floor = valid(v, u) && std::abs(dist(v, u) - offset(v, u)) < band;
        w(v, u) = floor ? 1.0f : 0.0f;
        in(v, u) = floor ? dist(v, u) : 0.0f;
      }
    cv::boxFilter(in, sum, CV_32F, {win, win}, {-1, -1}, false, cv::BORDER_CONSTANT);
    cv::boxFilter(w, count, CV_32F, {win, win}, {-1, -1}, false, cv::BORDER_CONSTANT);
    for (int v = 0; v < dist.rows; ++v)
      for (int u = 0; u < dist.cols; ++u)
        if (count(v, u) >= 1.0f)
          offset(v, u) = static_cast<float>(std::clamp<double>(sum(v, u) / count(v, u), -kMaxOffset_m, kMaxOffset_m));
  }
  return offset;
}

void orientTowardOrigin(Plane& p) {
  if (p.d < 0) {
    p.n = -p.n;
    p.d = -p.d;
  }
}
}  // namespace

double decodeDepthValue(std::uint16_t raw, DepthEncoding enc) {
  if (raw == 0) return 0.0;
  switch (enc) {
    case DepthEncoding::TumPng: return validOrZero(raw / 5000.0);
    case DepthEncoding::SunRotated: {
      const std::uint16_t mm = static_cast<std::uint16_t>((raw >> 3) | (raw << 13));
      return validOrZero(mm / 1000.0);
    }
    case DepthEncoding::NyuDisparity: {
      // NYU's raw dumps are little-endian inside a (big-endian) PGM: swap back.
      const std::uint16_t d = static_cast<std::uint16_t>((raw >> 8) | (raw << 8));
      if (d >= 1092) return 0.0;  // 2047 = no reading; the model diverges at 1092.5
      return validOrZero(351.3 / (1092.5 - d));
    }
  }
  return 0.0;
}

cv::Mat1f decodeDepth(const cv::Mat& raw16, DepthEncoding enc) {
  cv::Mat1f out(raw16.size(), 0.0f);
  if (raw16.type() != CV_16UC1) return cv::Mat1f();
  for (int v = 0; v < raw16.rows; ++v) {
    const auto* r = raw16.ptr<std::uint16_t>(v);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < raw16.cols; ++u) o[u] = static_cast<float>(decodeDepthValue(r[u], enc));
  }
  return out;
}

cv::Mat readDepth16(const std::string& path, std::string& error) {
  error.clear();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    error = "cannot open '" + path + "'";
    return {};
  }
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception& e) {
    error = "cannot decode '" + path + "': " + e.what();
    return {};
  }
  if (m.empty()) {
    error = "cannot decode '" + path + "' (not an image, or truncated)";
    return {};
  }
  if (m.type() != CV_16UC1) {
    error = "'" + path + "' is not a 16-bit single-channel image";
    return {};
  }
  return m;
}

PlaneFitResult fitPlaneRansac(const std::vector<Eigen::Vector3d>& pts, const PlaneFitOptions& opt) {
  PlaneFitResult r;
  if (pts.size() < 3) {
    r.error = "fewer than 3 points to fit a plane";
    return r;
  }
  std::mt19937_64 rng(opt.seed);
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  const double cosMax = opt.maxTilt_deg > 0 ? std::cos(opt.maxTilt_deg * kDeg) : -2.0;
  const Eigen::Vector3d expect = opt.expectedNormal.normalized();
  int best = 0;
  Plane bestPlane;
  for (int it = 0; it < opt.iterations; ++it) {
    const Eigen::Vector3d& a = pts[pick(rng)];
    const Eigen::Vector3d& b = pts[pick(rng)];
    const Eigen::Vector3d& c = pts[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    if (len < 1e-9) continue;
    Plane p;
    p.n = n / len;
    p.d = -p.n.dot(a);
    orientTowardOrigin(p);
    if (std::abs(p.n.dot(expect)) < cosMax) continue;
    int count = 0;
    for (const auto& q : pts) count += std::abs(p.distance(q)) < opt.inlierDistance_m;
    if (count > best) {
      best = count;
      bestPlane = p;
    }
  }
  if (best < 3) {
    r.error = "no plane with the expected orientation found";
    return r;
  }
  // Refine: least squares on the inliers, twice (the inlier set moves a little).
  Plane p = bestPlane;
  std::vector<Eigen::Vector3d> in;
  for (int pass = 0; pass < 2; ++pass) {
    in.clear();
    for (const auto& q : pts)
      if (std::abs(p.distance(q)) < opt.inlierDistance_m) in.push_back(q);
    if (in.size() < 3) break;
    p = planeThrough(in);
    orientTowardOrigin(p);
  }
  double ss = 0;
  int n = 0;
  for (const auto& q : pts) {
    const double e = p.distance(q);
    if (std::abs(e) < opt.inlierDistance_m) {
      ss += e * e;
      ++n;
    }
  }
  r.ok = n >= 3;
  r.plane = p;
  r.inliers = n;
  r.rms_m = n ? std::sqrt(ss / n) : 0;
  if (!r.ok) r.error = "the refined plane lost its inliers";
  return r;
}

Mount mountFromFloorPlane(const Plane& floor) {
  // The up vector in the camera frame of a mount with pitch t and roll f is
  // (-sin f cos t, -cos f cos t, -sin t) (from CameraModel::robotFromCamera:
  // R = Ry(t) Rx(f) B, up_cam = R^T z); invert it.
  const Eigen::Vector3d up = floor.n.normalized();
  Mount m;
  m.height_m = floor.d;
  m.pitch_deg = std::asin(std::clamp(-up.z(), -1.0, 1.0)) / kDeg;
  m.roll_deg = std::atan2(-up.x(), -up.y()) / kDeg;
  m.yaw_deg = 0;
  m.x_m = m.y_m = 0;
  return m;
}

DepthLabels deriveFloorLabels(const cv::Mat1f& depth, const DepthLabelOptions& opt) {
  DepthLabels out;
  if (depth.empty()) {
    out.error = "empty depth image";
    return out;
  }
  const int W = depth.cols, H = depth.rows;
  auto backProject = [&](int u, int v, float z) {
    return Eigen::Vector3d((u - opt.cx) / opt.fx * z, (v - opt.cy) / opt.fy * z, z);
  };
  std::vector<Eigen::Vector3d> pts;
  const int v0 = std::clamp(static_cast<int>(H * (1.0 - opt.lowerFraction)), 0, H - 1);
  const int step = std::max(1, opt.sampleStep_px);
  for (int v = v0; v < H; v += step)
    for (int u = 0; u < W; u += step) {
      const float z = depth(v, u);
      if (z > 0) pts.push_back(backProject(u, v, z));
    }
  if (pts.size() < 50) {
    out.error = "too few valid depth pixels in the lower image (" + std::to_string(pts.size()) + ")";
    return out;
  }
  const PlaneFitResult fit = fitPlaneRansac(pts, opt.fit);
  if (!fit.ok) {
    out.error = "floor plane fit failed: " + fit.error;
    return out;
  }
  out.plane = fit.plane;
  out.inliers = fit.inliers;
  out.rms_m = fit.rms_m;
  out.label.create(H, W);
  out.valid.create(H, W);
  cv::Mat1f dist(H, W, 0.0f);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const float z = depth(v, u);
      out.valid(v, u) = z > 0 ? 255 : 0;
      if (z > 0) dist(v, u) = static_cast<float>(fit.plane.distance(backProject(u, v, z)));
    }
  const cv::Mat1f offset = localFloorOffset(dist, out.valid, opt.floorBand_m);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      out.label(v, u) = (out.valid(v, u) && std::abs(dist(v, u) - offset(v, u)) < opt.floorBand_m) ? 0 : 255;
  out.camera.name = "depth_derived";
  out.camera.width = W;
  out.camera.height = H;
  out.camera.fx = opt.fx;
  out.camera.fy = opt.fy;
  out.camera.cx = opt.cx;
  out.camera.cy = opt.cy;
  out.camera.dist = {0, 0, 0, 0, 0};
  out.camera.mount = mountFromFloorPlane(fit.plane);
  out.ok = true;
  return out;
}

}  // namespace sightline
