// Seed 002 detectors on the real five-frame NYU Depth v2 sequence with camera
// poses (shared/data/real/nyu-raw-sequence, see PROVENANCE.md there). The
// floor plane comes from frame 1's depth (RANSAC); each camera pose becomes a
// planar robot pose on that floor plus a mount (height, pitch, roll). Prints
// what the homography and detectors find; asserts they run and stay sane.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include "sightline/perception/two_frame/ground_homography.hpp"
#include "sightline/perception/two_frame/region_disparity_detector.hpp"
#include "sightline/perception/two_frame/warp_subtract_detector.hpp"

using namespace sightline;
namespace fs = std::filesystem;

namespace {

fs::path dataDir() {
  if (const char* e = std::getenv("SIGHTLINE_REAL_DATA")) return fs::path(e) / "nyu-raw-sequence";
  for (const char* rel : {"/../shared/data/real", "/../../shared/data/real"}) {
    const fs::path p = fs::path(std::string(SIGHTLINE_SOURCE_DIR) + rel) / "nyu-raw-sequence";
    if (fs::exists(p / "pose.txt")) return p;
  }
  return {};
}

struct CamPose {
  Eigen::Matrix3d R;  // camera -> world
  Eigen::Vector3d C;  // centre in world
};

struct Real {
  CameraModel cam;
  std::vector<cv::Mat> images;
  std::vector<cv::Mat1w> depth;
  std::vector<CamPose> poses;
  Eigen::Vector3d n, p0, e1, e2;  // floor plane (n up, toward the cameras) and its basis
  std::vector<Pose2D> robot;
};

Eigen::Vector3d backProject(const CameraModel& c, int u, int v, double z) {
  return {(u - c.cx) / c.fx * z, (v - c.cy) / c.fy * z, z};
}

bool load(Real& r, std::string& why) {
  const fs::path d = dataDir();
  if (d.empty()) {
    why = "nyu-raw-sequence not found (set SIGHTLINE_REAL_DATA)";
    return false;
  }
  r.cam.width = 640;
  r.cam.height = 480;
  r.cam.fx = 518.0, r.cam.fy = 519.0, r.cam.cx = 325.5, r.cam.cy = 253.5;  // intrinsics.txt
  std::ifstream pf(d / "pose.txt");
  for (int i = 1; i <= 5; ++i) {
    double tx, ty, tz, qx, qy, qz, qw;
    if (!(pf >> tx >> ty >> tz >> qx >> qy >> qz >> qw)) {
      why = "pose.txt: fewer than 5 poses";
      return false;
    }
    r.poses.push_back({Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix(), {tx, ty, tz}});
    r.images.push_back(cv::imread((d / "color" / (std::to_string(i) + ".png")).string(), cv::IMREAD_COLOR));
    r.depth.push_back(cv::imread((d / "depth" / (std::to_string(i) + ".pgm")).string(), cv::IMREAD_UNCHANGED));
    if (r.images.back().empty() || r.depth.back().empty()) {
      why = "missing colour or depth image " + std::to_string(i);
      return false;
    }
  }
  return true;
}

// RANSAC floor plane from frame 1's lower half; normal near the camera's down axis.
void fitFloor(Real& r) {
  std::vector<Eigen::Vector3d> pts;
  const CamPose& P = r.poses[0];
  for (int v = 240; v < 480; v += 4)
    for (int u = 0; u < 640; u += 4) {
      const double z = r.depth[0](v, u) / 1000.0;
      if (z > 0.3 && z < 6) pts.push_back(P.R * backProject(r.cam, u, v, z) + P.C);
    }
  ASSERT_GT(pts.size(), 500u);
  const Eigen::Vector3d down = P.R * Eigen::Vector3d(0, 1, 0);
  cv::RNG rng(5);
  size_t bestIn = 0;
  for (int it = 0; it < 300; ++it) {
    const auto& a = pts[static_cast<size_t>(rng.uniform(0, static_cast<int>(pts.size())))];
    const auto& b = pts[static_cast<size_t>(rng.uniform(0, static_cast<int>(pts.size())))];
    const auto& c = pts[static_cast<size_t>(rng.uniform(0, static_cast<int>(pts.size())))];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-6) continue;
    n.normalize();
    if (std::abs(n.dot(down)) < std::cos(35 * M_PI / 180)) continue;
    size_t in = 0;
    for (const auto& p : pts) in += std::abs(n.dot(p - a)) < 0.02;
    if (in > bestIn) {
      bestIn = in;
      r.n = n.dot(P.C - a) > 0 ? n : -n;
      r.p0 = a;
    }
  }
  ASSERT_GT(bestIn, pts.size() / 5) << "no floor plane in frame 1";
  const Eigen::Vector3d f0 = P.R * Eigen::Vector3d(0, 0, 1);
  r.e1 = (f0 - r.n * r.n.dot(f0)).normalized();
  r.e2 = r.n.cross(r.e1);
  // Robot pose: camera centre projected on the floor, heading = optical axis on the floor.
  for (const auto& cp : r.poses) {
    const Eigen::Vector3d f = cp.R * Eigen::Vector3d(0, 0, 1);
    r.robot.push_back({r.e1.dot(cp.C - r.p0), r.e2.dot(cp.C - r.p0), std::atan2(r.e2.dot(f), r.e1.dot(f))});
  }
  // Mount from frame 1: height above the floor, pitch below the floor plane, roll.
  const Eigen::Vector3d x0 = P.R * Eigen::Vector3d(1, 0, 0);
  r.cam.mount.height_m = r.n.dot(P.C - r.p0);
  r.cam.mount.pitch_deg = std::asin(-r.n.dot(f0)) * 180 / M_PI;
  r.cam.mount.roll_deg = std::asin(r.n.dot(x0)) * 180 / M_PI;  // camera x tilted up = rolled
}

}  // namespace

TEST(Seed002Real, NyuSequenceHomographyAndDetectorsRunAndStaySane) {
  Real r;
  std::string why;
  if (!load(r, why)) GTEST_SKIP() << why;
  fitFloor(r);
  if (HasFatalFailure()) return;
  printf("[nyu] floor: camera height %.3f m, pitch %.1f deg, roll %.1f deg\n", r.cam.mount.height_m,
         r.cam.mount.pitch_deg, r.cam.mount.roll_deg);
  EXPECT_GT(r.cam.mount.height_m, 0.8);  // PROVENANCE: hand-held at 1.3-1.4 m, 13-16 deg down
  EXPECT_LT(r.cam.mount.height_m, 2.0);
  for (size_t k = 1; k < 5; ++k) {
    const double b = std::hypot(r.robot[k].x_m - r.robot[k - 1].x_m, r.robot[k].y_m - r.robot[k - 1].y_m);
    printf("[nyu] frames %zu-%zu: baseline %.0f mm, dtheta %.1f deg, camera height %.3f m\n", k, k + 1, b * 1e3,
           wrapAngle(r.robot[k].theta_rad - r.robot[k - 1].theta_rad) * 180 / M_PI, r.n.dot(r.poses[k].C - r.p0));
  }
  // The planar homography against the true 6-DoF motion: floor pixels of frame 1
  // (depth within 2 cm of the plane) mapped into frame 2.
  const cv::Matx33d h = two_frame::groundHomography(r.cam, r.robot[0], r.robot[1]);
  std::vector<double> err;
  for (int v = 300; v < 480; v += 8)
    for (int u = 0; u < 640; u += 8) {
      const double z = r.depth[0](v, u) / 1000.0;
      if (z <= 0.3) continue;
      const Eigen::Vector3d pw = r.poses[0].R * backProject(r.cam, u, v, z) + r.poses[0].C;
      if (std::abs(r.n.dot(pw - r.p0)) > 0.02) continue;
      const Eigen::Vector3d pc = r.poses[1].R.transpose() * (pw - r.poses[1].C);
      if (pc.z() <= 0.1) continue;
      const auto q = two_frame::applyHomography(h, {static_cast<double>(u), static_cast<double>(v)});
      if (!q) continue;
      err.push_back(std::hypot(q->x - (r.cam.fx * pc.x() / pc.z() + r.cam.cx), q->y - (r.cam.fy * pc.y() / pc.z() + r.cam.cy)));
    }
  ASSERT_GT(err.size(), 20u);
  std::nth_element(err.begin(), err.begin() + static_cast<long>(err.size() / 2), err.end());
  const double med = err[err.size() / 2];
  printf("[nyu] planar homography 1->2 vs true motion on %zu floor pixels: median error %.1f px\n", err.size(), med);
  EXPECT_TRUE(std::isfinite(med));

  AnalyticGroundModel ground(r.cam);
  ParamTable table;
  table.add(WarpSubtractDetector::params());
  table.add(RegionDisparityDetector::params());
  for (bool widened : {false, true}) {
    ParamValues p(&table);
    if (widened) {  // the sequence's baselines (hundreds of mm) and turns are far outside 002's band
      for (const char* d : {"warp_subtract", "region_disparity"}) {
        ASSERT_EQ(p.set(std::string(d) + ".max_baseline_mm", 1000), "");
        ASSERT_EQ(p.set(std::string(d) + ".max_heading_deg", 45), "");
        ASSERT_EQ(p.set(std::string(d) + ".max_age_s", 30), "");
      }
    }
    WarpSubtractDetector ws;
    RegionDisparityDetector rd;
    for (size_t k = 0; k < 5; ++k) {
      Frame f;
      f.image = r.images[k];
      f.seq = k;
      f.t_s = static_cast<double>(k);
      f.odomPose = r.robot[k];
      DetectorInput in;
      in.frame = &f;
      in.ground = &ground;
      in.params = &p;
      for (Detector* det : {static_cast<Detector*>(&ws), static_cast<Detector*>(&rd)}) {
        Evidence ev;
        det->detect(in, ev);
        ASSERT_EQ(ev.map.size(), f.image.size());
        double lo, hi;
        cv::minMaxLoc(ev.map, &lo, &hi);
        EXPECT_GE(lo, 0.0);
        EXPECT_LE(hi, 1.0);
        const int status = static_cast<int>(ev.diagnostics.at("pair_status"));
        if (status != 0) {
          EXPECT_EQ(hi, 0.0) << "neutral evidence without a pair";
        }
        // Depth-derived obstacle pixels: more than 5 cm above the fitted floor.
        int obs = 0, obsHit = 0, flo = 0, floHit = 0;
        for (int v = 0; v < 480; v += 2)
          for (int u = 0; u < 640; u += 2) {
            const double z = r.depth[k](v, u) / 1000.0;
            if (z <= 0.3) continue;
            const Eigen::Vector3d pw = r.poses[k].R * backProject(r.cam, u, v, z) + r.poses[k].C;
            const bool isObs = r.n.dot(pw - r.p0) > 0.05;
            const bool hit = ev.map(v, u) > 0.5f;
            (isObs ? obs : flo) += 1;
            (isObs ? obsHit : floHit) += hit;
          }
        printf("[nyu] %s %s frame %zu: pair %s, obstacle evidence on %.0f %% of depth-obstacle and %.0f %% of "
               "depth-floor pixels\n",
               widened ? "widened" : "default", det->name().c_str(), k + 1,
               two_frame::pairStatusName(static_cast<two_frame::PairStatus>(status)), obs ? 100.0 * obsHit / obs : 0.0,
               flo ? 100.0 * floHit / flo : 0.0);
        if (!widened) {
          EXPECT_NE(status, 0) << "default 50-100 mm band: the hand-held sequence has no pair";
        }
      }
    }
  }
}
