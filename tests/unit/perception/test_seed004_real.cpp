// Seed 004 on real footage: the five-frame NYU Depth v2 raw sequence with
// camera poses (../shared/data/real/nyu-raw-sequence, see PROVENANCE.md). The
// floor plane is fitted to frame 1's depth (RANSAC); feature truth is
// "derived from depth": a feature's height above that plane from the current
// frame's depth. Hand-held camera, so the chain gets 6-DoF poses directly.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "seed004_scene.hpp"
#include "sightline/perception/features/ipt_detector.hpp"

using namespace sightline;
using namespace sightline::features;
namespace fs = std::filesystem;

namespace {

fs::path sequenceDir() {
  if (const char* e = std::getenv("SIGHTLINE_REAL_DATA")) return fs::path(e) / "nyu-raw-sequence";
  for (const char* rel : {"../shared/data/real", "../../shared/data/real"}) {
    const fs::path p = fs::path(SIGHTLINE_SOURCE_DIR) / rel / "nyu-raw-sequence";
    if (fs::exists(p / "pose.txt")) return p;
  }
  return {};
}

struct RealSequence {
  CameraModel cam;
  std::vector<cv::Mat> gray, depth_mm;
  std::vector<Eigen::Isometry3d> worldFromCam;  // pose.txt: camera to world
};

bool load(const fs::path& dir, RealSequence& s, std::string& err) {
  s.cam = CameraModel{};
  s.cam.width = 640;
  s.cam.height = 480;
  std::ifstream in(dir / "intrinsics.txt");
  std::string key;
  double val;
  while (in >> key >> val) {
    if (key == "fx") s.cam.fx = val;
    if (key == "fy") s.cam.fy = val;
    if (key == "cx") s.cam.cx = val;
    if (key == "cy") s.cam.cy = val;
    in.ignore(1000, '\n');
  }
  std::ifstream poses(dir / "pose.txt");
  double tx, ty, tz, qx, qy, qz, qw;
  while (poses >> tx >> ty >> tz >> qx >> qy >> qz >> qw) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(tx, ty, tz);
    s.worldFromCam.push_back(T);
  }
  for (size_t i = 1; i <= s.worldFromCam.size(); ++i) {
    cv::Mat c = cv::imread((dir / "color" / (std::to_string(i) + ".png")).string(), cv::IMREAD_GRAYSCALE);
    cv::Mat d = cv::imread((dir / "depth" / (std::to_string(i) + ".pgm")).string(), cv::IMREAD_UNCHANGED);
    if (c.empty() || d.empty() || d.type() != CV_16UC1) {
      err = "cannot read frame " + std::to_string(i);
      return false;
    }
    s.gray.push_back(c);
    s.depth_mm.push_back(d);
  }
  return s.gray.size() == 5;
}

Eigen::Vector3d backProject(const CameraModel& c, int u, int v, double z) {
  return {(u - c.cx) / c.fx * z, (v - c.cy) / c.fy * z, z};
}

// RANSAC plane (n . p = d, |n| = 1, world frame) over the lower half of frame 0.
bool fitFloor(const RealSequence& s, Eigen::Vector3d& n, double& d) {
  std::vector<Eigen::Vector3d> pts;
  for (int v = s.cam.height / 2; v < s.cam.height; v += 4)
    for (int u = 0; u < s.cam.width; u += 4) {
      const double z = s.depth_mm[0].at<uint16_t>(v, u) / 1000.0;
      if (z > 0.3 && z < 6) pts.push_back(s.worldFromCam[0] * backProject(s.cam, u, v, z));
    }
  if (pts.size() < 100) return false;
  std::mt19937 rng(1);
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  size_t best = 0;
  for (int it = 0; it < 400; ++it) {
    const Eigen::Vector3d a = pts[pick(rng)], b = pts[pick(rng)], c = pts[pick(rng)];
    Eigen::Vector3d nn = (b - a).cross(c - a);
    if (nn.norm() < 1e-6) continue;
    nn.normalize();
    const double dd = nn.dot(a);
    size_t in = 0;
    for (const auto& p : pts) in += std::abs(nn.dot(p) - dd) < 0.02;
    if (in > best) best = in, n = nn, d = dd;
  }
  // Normal toward the camera (up).
  if (n.dot(s.worldFromCam[0].translation()) - d < 0) n = -n, d = -d;
  return best > pts.size() / 4;
}

}  // namespace

TEST(Seed004Real, nyuRawSequence_runsAndClassifiesAgainstDepthDerivedHeights) {
  const fs::path dir = sequenceDir();
  if (dir.empty()) GTEST_SKIP() << "real data not found (set SIGHTLINE_REAL_DATA)";
  RealSequence s;
  std::string err;
  ASSERT_TRUE(load(dir, s, err)) << err;
  Eigen::Vector3d n;
  double d = 0;
  ASSERT_TRUE(fitFloor(s, n, d));
  // Floor frame: z = n, origin on the plane under camera 0.
  const Eigen::Vector3d c0 = s.worldFromCam[0].translation();
  const Eigen::Vector3d origin = c0 - (n.dot(c0) - d) * n;
  Eigen::Vector3d ex = (Eigen::Vector3d::UnitX() - n.x() * n).normalized();
  Eigen::Matrix3d floorFromWorld;
  floorFromWorld.row(0) = ex.transpose();
  floorFromWorld.row(1) = n.cross(ex).transpose();
  floorFromWorld.row(2) = n.transpose();
  const double camHeight0 = n.dot(c0) - d;
  std::printf("[seed004 real] camera 0 height above the fitted floor %.2f m\n", camHeight0);
  EXPECT_GT(camHeight0, 1.0);  // PROVENANCE: hand-held at about 1.3-1.4 m
  EXPECT_LT(camHeight0, 1.7);

  for (int method = 0; method < 3; ++method) {
    ParamTable t(IptDetector::params());
    ParamValues v(&t);
    v.set("ipt.features", method);
    const ChainParams p = chainParamsFrom(v);
    IptFeatureChain chain;
    int floorN = 0, floorOk = 0, obstN = 0, obstOk = 0, pairs = 0, classified = 0;
    for (size_t i = 0; i < s.gray.size(); ++i) {
      CameraPose3D pose;
      pose.worldFromCamera = floorFromWorld * s.worldFromCam[i].linear();
      pose.centre_m = floorFromWorld * (s.worldFromCam[i].translation() - origin);
      chain.process(s.gray[i], s.cam, pose, p);
      const auto& ev = chain.evidence();
      ASSERT_EQ(ev.size(), s.gray[i].size());
      double lo = 0, hi = 0;
      cv::minMaxLoc(ev, &lo, &hi);
      EXPECT_GE(lo, 0.0);
      EXPECT_LE(hi, 1.0);
      if (!chain.hasPair()) continue;
      ++pairs;
      cv::Mat bgr;
      cv::cvtColor(s.gray[i], bgr, cv::COLOR_GRAY2BGR);
      test004::dumpDebug("nyu_m" + std::to_string(method) + "_f" + std::to_string(i + 1), bgr, chain);
      for (const ClassifiedFeature& f : chain.features()) {
        if (f.cls == FeatureClass::Rejected || f.cls == FeatureClass::Far) continue;
        ++classified;
        const int u = cvRound(f.curPx.x), vv = cvRound(f.curPx.y);
        const double z = s.depth_mm[i].at<uint16_t>(vv, u) / 1000.0;
        if (z <= 0.3) continue;
        const Eigen::Vector3d pw = s.worldFromCam[i] * backProject(s.cam, u, vv, z);
        const double h = n.dot(pw) - d;
        if (std::abs(h) < 0.03) {
          ++floorN;
          floorOk += f.cls == FeatureClass::Floor;
        } else if (h > 0.15) {
          ++obstN;
          obstOk += f.cls == FeatureClass::Obstacle || f.cls == FeatureClass::Above;
        }
      }
      std::printf("[seed004 real] method %d frame %zu: pair age %d baseline %.2f m, %d features, %d obstacle, %d "
                  "floor, %d rejected, %d contacts\n",
                  method, i + 1, chain.pairAge(), chain.pairBaseline_m(),
                  int(chain.diagnostics().at("features")), int(chain.diagnostics().at("features_obstacle")),
                  int(chain.diagnostics().at("features_floor")), int(chain.diagnostics().at("features_rejected")),
                  int(chain.diagnostics().at("contacts")));
    }
    std::printf("[seed004 real] method %d: floor (|h| < 3 cm) called floor %d/%d, obstacle (h > 15 cm) called "
                "obstacle %d/%d\n",
                method, floorOk, floorN, obstOk, obstN);
    EXPECT_EQ(pairs, 4) << "method " << method;  // every frame after the first moves by > 5 cm
    EXPECT_GT(classified, 20) << "method " << method;
    // Sanity against the depth-derived heights: most elevated points are
    // called obstacle (their floor points move by decimetres), and most floor
    // points are not.
    if (obstN >= 10) {
      EXPECT_GE(obstOk, obstN * 7 / 10) << "method " << method;
    }
    if (floorN >= 10) {
      EXPECT_GE(floorOk, floorN / 2) << "method " << method;
    }
  }
}
