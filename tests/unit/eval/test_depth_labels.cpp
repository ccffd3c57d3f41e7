#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "sightline/geometry/ground_model.hpp"
#include "sightline/eval/depth_labels.hpp"

#include <opencv2/imgcodecs.hpp>

using namespace sightline;
namespace fs = std::filesystem;

namespace {

// Points on the plane n.p + d = 0 (unit n) scattered over a patch, plus noise.
std::vector<Eigen::Vector3d> planePoints(const Eigen::Vector3d& n, double d, int count, double noise_m,
                                         std::mt19937& rng) {
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  std::uniform_real_distribution<double> span(-2.0, 2.0);
  std::normal_distribution<double> e(0.0, noise_m);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < count; ++i) p.push_back(-d * n + span(rng) * u + span(rng) * v + e(rng) * n);
  return p;
}

// Label options for depth rendered with `cam`'s intrinsics (fitting on every other pixel).
DepthLabelOptions syntheticOptions(const CameraModel& cam) {
  DepthLabelOptions opt;
  opt.fx = opt.fy = cam.fx;
  opt.cx = cam.cx;
  opt.cy = cam.cy;
  opt.sampleStep_px = 2;
  return opt;
}

}  // namespace

TEST(PlaneFit, knownPlaneWithOutliers_isRecovered) {
  std::mt19937 rng(7);
  const Eigen::Vector3d n = Eigen::Vector3d(0.05, -0.9, -0.35).normalized();
  const double d = 0.8;
  auto pts = planePoints(n, d, 600, 0.004, rng);
  // 40 % outliers: a box-shaped cloud above the plane.
  std::uniform_real_distribution<double> box(-1.5, 1.5);
  for (int i = 0; i < 400; ++i) pts.push_back(Eigen::Vector3d(box(rng), box(rng) - 0.2, 2.0 + box(rng)));
  PlaneFitOptions opt;
  opt.inlierDistance_m = 0.02;
  const PlaneFitResult r = fitPlaneRansac(pts, opt);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_GT(r.plane.n.dot(n), 0.9995);  // within ~1.8 deg
  EXPECT_NEAR(r.plane.d, d, 0.01);
  EXPECT_GE(r.inliers, 590);
  EXPECT_LE(r.inliers, 600 + 40);  // few outliers happen to lie in the band
  EXPECT_LT(r.rms_m, 0.008);
}

TEST(PlaneFit, wallDominatesButFloorOrientationRequired_floorChosen) {
  std::mt19937 rng(3);
  const Eigen::Vector3d floorN(0, -1, 0), wallN(0, 0, -1);
  auto pts = planePoints(floorN, 0.5, 300, 0.003, rng);
  auto wall = planePoints(wallN, 2.0, 700, 0.003, rng);  // more points on a wall 2 m ahead
  pts.insert(pts.end(), wall.begin(), wall.end());
  PlaneFitOptions opt;
  opt.maxTilt_deg = 40;
  const PlaneFitResult r = fitPlaneRansac(pts, opt);
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.plane.n.dot(floorN), 0.999);
  EXPECT_NEAR(r.plane.d, 0.5, 0.01);
}

TEST(PlaneFit, tooFewPoints_isRefusedWithMessage) {
  const PlaneFitResult r = fitPlaneRansac({{0, 0, 1}, {1, 0, 1}}, PlaneFitOptions{});
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.error.empty());
}

TEST(DepthDecode, tumValues_areFifthsOfMillimetres) {
  cv::Mat raw(1, 3, CV_16UC1);
  raw.at<std::uint16_t>(0, 0) = 5000;
  raw.at<std::uint16_t>(0, 1) = 12345;
  raw.at<std::uint16_t>(0, 2) = 0;
  const cv::Mat1f m = decodeDepth(raw, DepthEncoding::TumPng);
  EXPECT_FLOAT_EQ(m(0, 0), 1.0f);
  EXPECT_NEAR(m(0, 1), 2.469, 1e-4);
  EXPECT_EQ(m(0, 2), 0.0f);
}

TEST(DepthDecode, sunValues_areRotatedRightByThree) {
  // 1234 mm stored rotated left by 3 bits.
  const std::uint16_t mm = 1234;
  const std::uint16_t stored = static_cast<std::uint16_t>((mm << 3) | (mm >> 13));
  EXPECT_NEAR(decodeDepthValue(stored, DepthEncoding::SunRotated), 1.234, 1e-9);
  // A value with high bits set survives the rotation (mm = 0x2001 = 8193).
  const std::uint16_t mm2 = 0x2001;
  const std::uint16_t stored2 = static_cast<std::uint16_t>((mm2 << 3) | (mm2 >> 13));
  EXPECT_NEAR(decodeDepthValue(stored2, DepthEncoding::SunRotated), 8.193, 1e-9);
}

TEST(DepthDecode, nyuDisparity_isByteSwappedThenInverted) {
  auto swapped = [](std::uint16_t v) { return static_cast<std::uint16_t>((v >> 8) | (v << 8)); };
  EXPECT_NEAR(decodeDepthValue(swapped(900), DepthEncoding::NyuDisparity), 351.3 / 192.5, 1e-9);
  EXPECT_EQ(decodeDepthValue(swapped(2047), DepthEncoding::NyuDisparity), 0.0);  // no reading
  EXPECT_EQ(decodeDepthValue(900, DepthEncoding::NyuDisparity), 0.0);  // unswapped 900 = 0x8403: invalid
}

TEST(DepthDecode, wrongType_givesEmpty) {
  const cv::Mat raw(2, 2, CV_8UC1, cv::Scalar(3));
  EXPECT_TRUE(decodeDepth(raw, DepthEncoding::TumPng).empty());
}

TEST(Depth16, bigEndianPgmSamples_readInHostOrder_andBadFilesRefused) {
  const fs::path dir = fs::temp_directory_path() / "sightline_test_pgm";
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "ok.pgm", std::ios::binary);
    f << "P5\n# comment\n3 1\n65535\n";
    const unsigned char b[] = {0x01, 0x02, 0xff, 0x00, 0x00, 0x07};
    f.write(reinterpret_cast<const char*>(b), sizeof b);
    std::ofstream t(dir / "short.pgm", std::ios::binary);
    t << "P5 3 1 65535\n" << "ab";
    std::ofstream g(dir / "p2.pgm");
    g << "P2 3 1 255\n1 2 3\n";
  }
  std::string err;
  const cv::Mat m = readDepth16((dir / "ok.pgm").string(), err);
  ASSERT_TRUE(err.empty()) << err;
  ASSERT_EQ(m.cols, 3);
  EXPECT_EQ(m.at<std::uint16_t>(0, 0), 0x0102);
  EXPECT_EQ(m.at<std::uint16_t>(0, 1), 0xff00);
  EXPECT_EQ(m.at<std::uint16_t>(0, 2), 0x0007);
  EXPECT_TRUE(readDepth16((dir / "short.pgm").string(), err).empty());
  EXPECT_NE(err.find("short.pgm"), std::string::npos) << err;
  EXPECT_TRUE(readDepth16((dir / "p2.pgm").string(), err).empty());
  EXPECT_NE(err.find("16-bit"), std::string::npos) << err;
  EXPECT_TRUE(readDepth16((dir / "missing.pgm").string(), err).empty());
  EXPECT_NE(err.find("cannot open"), std::string::npos) << err;
  fs::remove_all(dir);
}

// The real NYU raw PGM: cv::imread gives exactly the big-endian samples (read
// here byte by byte), and the TUM/SUN PNGs the values IMREAD_UNCHANGED gives.
TEST(Depth16, realFrames_readAsTheFormatSays) {
  const fs::path dir = fs::path(SIGHTLINE_REAL_DATA_DIR) / "rgbd-frames";
  if (!fs::exists(dir / "NYU_depth.pgm")) GTEST_SKIP() << "no real frames at " << dir;
  std::ifstream in(dir / "NYU_depth.pgm", std::ios::binary);
  std::string magic;
  int w = 0, h = 0, maxval = 0;
  in >> magic >> w >> h >> maxval;
  in.get();  // the single whitespace before the samples (no comments in this file)
  ASSERT_EQ(magic, "P5");
  ASSERT_GT(maxval, 255);
  std::vector<unsigned char> bytes(static_cast<size_t>(w) * h * 2);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  ASSERT_EQ(in.gcount(), static_cast<std::streamsize>(bytes.size()));
  std::string err;
  const cv::Mat m = readDepth16((dir / "NYU_depth.pgm").string(), err);
  ASSERT_TRUE(err.empty()) << err;
  ASSERT_EQ(m.cols, w);
  ASSERT_EQ(m.rows, h);
  long long differ = 0, nonzero = 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const size_t i = (static_cast<size_t>(v) * w + u) * 2;
      const std::uint16_t be = static_cast<std::uint16_t>((bytes[i] << 8) | bytes[i + 1]);
      differ += m.at<std::uint16_t>(v, u) != be;
      nonzero += be != 0;
    }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(nonzero, w * h / 2);
  // Decoded (byte swap, then Kinect disparity -> metres) it is indoor depth.
  const cv::Mat1f d = decodeDepth(m, DepthEncoding::NyuDisparity);
  double lo = 0, hi = 0;
  cv::minMaxLoc(d, &lo, &hi, nullptr, nullptr, d > 0);
  EXPECT_GT(lo, 0.3);
  EXPECT_LT(hi, 12.0);
  for (const char* png : {"TUM_depth.png", "SUN_depth.png"}) {
    const cv::Mat a = readDepth16((dir / png).string(), err);
    ASSERT_TRUE(err.empty()) << err;
    const cv::Mat b = cv::imread((dir / png).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(b.type(), CV_16UC1);
    EXPECT_EQ(cv::countNonZero(a != b), 0) << png;
  }
}

// A depth image rendered from a known mount: floor everywhere plus a box; the
// labels and the recovered mount must match.
TEST(DepthLabels, syntheticFloorAndBox_mountAndLabelsRecovered) {
  CameraModel cam;
  cam.width = 160;
  cam.height = 120;
  cam.fx = cam.fy = 131.25;  // 525 / 4
  cam.cx = 79.5;
  cam.cy = 59.5;
  cam.mount = Mount{0.9, 18.0, 2.0, 0, 0, 0};
  const Eigen::Matrix3d R = cam.robotFromCamera();
  const Eigen::Vector3d c = cam.positionInRobot();
  cv::Mat1f depth(cam.height, cam.width, 0.0f);
  cv::Mat1b truth(cam.height, cam.width, uchar(255));
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d rc((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);  // z = 1 in the camera
      const Eigen::Vector3d rr = R * rc;
      if (u > 100 && u < 130 && v > 60) {
        depth(v, u) = 0.8f;  // a box face 0.8 m ahead (well above the floor band in these pixels)
        continue;
      }
      if (rr.z() >= -1e-6) continue;  // above the horizon: no depth
      const double t = -c.z() / rr.z();  // z-depth, since rc.z = 1
      if (t > 8.0) continue;
      depth(v, u) = static_cast<float>(t);
      truth(v, u) = 0;
    }
  const DepthLabelOptions opt = syntheticOptions(cam);
  const DepthLabels l = deriveFloorLabels(depth, opt);
  ASSERT_TRUE(l.ok) << l.error;
  EXPECT_NEAR(l.camera.mount.height_m, 0.9, 0.005);
  EXPECT_NEAR(l.camera.mount.pitch_deg, 18.0, 0.2);
  EXPECT_NEAR(l.camera.mount.roll_deg, 2.0, 0.2);
  int wrong = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u)
      if (l.valid(v, u)) wrong += (l.label(v, u) != truth(v, u));
  EXPECT_LT(wrong, 5);
  EXPECT_EQ(l.label(110, 115), 255);  // on the box
  EXPECT_EQ(l.valid(0, 0), 0);        // sky: no depth, not scored
  // The recovered mount makes the ground model agree with the depth: the floor
  // point seen at a pixel is at the depth-implied distance.
  const AnalyticGroundModel g(l.camera);
  const auto fp = g.pixelToFloor(40, 110);
  ASSERT_TRUE(fp.has_value());
  const float z = depth(110, 40);
  const Eigen::Vector3d pc((40 - cam.cx) / cam.fx * z, (110 - cam.cy) / cam.fy * z, z);
  const Eigen::Vector3d pr = R * pc + c;
  EXPECT_NEAR(fp->range_m(), std::hypot(pr.x(), pr.y()), 0.02);
}

TEST(DepthLabels, noDepth_isRefusedWithMessage) {
  const DepthLabels l = deriveFloorLabels(cv::Mat1f(120, 160, 0.0f), DepthLabelOptions{});
  EXPECT_FALSE(l.ok);
  EXPECT_NE(l.error.find("too few"), std::string::npos);
}

// A floor that rises smoothly by up to 6 cm toward the right of the view (a
// depth camera's distortion at the image corner, an uneven floor) is still
// floor; a flat box 5 cm high standing on the floor is not, nor is a tall one.
TEST(DepthLabels, smoothlyRisingFloorIsFloor_lowAndTallBoxesAreNot) {
  CameraModel cam;
  cam.width = 160;
  cam.height = 120;
  cam.fx = cam.fy = 131.25;
  cam.cx = 79.5;
  cam.cy = 59.5;
  cam.mount = Mount{1.2, 25.0, 0.0, 0, 0, 0};
  const Eigen::Matrix3d R = cam.robotFromCamera();
  const Eigen::Vector3d c = cam.positionInRobot();
  // Height of the floor at (x forward, y left): flat on the left, rising 6 cm over the last metre to the right.
  const auto floorHeight = [](double, double y) { return 0.06 * std::clamp((-0.4 - y) / 1.0, 0.0, 1.0); };
  const auto inLowBox = [](double x, double y) { return x > 2.0 && x < 2.5 && y > 0.1 && y < 0.6; };
  cv::Mat1f depth(cam.height, cam.width, 0.0f);
  cv::Mat1b truth(cam.height, cam.width, uchar(255));
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d rc((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const Eigen::Vector3d rr = R * rc;
      if (u > 20 && u < 40 && v > 50 && v < 90) {
        depth(v, u) = 1.0f;  // a tall box face 1 m ahead
        continue;
      }
      if (rr.z() >= -1e-6) continue;
      const Eigen::Vector3d top = c + (-(c.z() - 0.05) / rr.z()) * rr;  // the ray at the low box's top
      if (inLowBox(top.x(), top.y())) {
        depth(v, u) = static_cast<float>(-(c.z() - 0.05) / rr.z());
        continue;  // truth stays obstacle
      }
      double t = -c.z() / rr.z();
      for (int k = 0; k < 8; ++k) {  // the ray meets the rising floor
        const Eigen::Vector3d p = c + t * rr;
        t = (floorHeight(p.x(), p.y()) - c.z()) / rr.z();
      }
      if (t > 8.0) continue;
      depth(v, u) = static_cast<float>(t);
      truth(v, u) = 0;
    }
  const DepthLabelOptions opt = syntheticOptions(cam);
  const DepthLabels l = deriveFloorLabels(depth, opt);
  ASSERT_TRUE(l.ok) << l.error;
  int floorPx = 0, floorWrong = 0, risenPx = 0, risenWrong = 0, lowBoxPx = 0, lowBoxWrong = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      if (!l.valid(v, u)) continue;
      const Eigen::Vector3d rr = R * Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const Eigen::Vector3d p = c + static_cast<double>(depth(v, u)) * rr;
      if (truth(v, u) == 0) {
        ++floorPx;
        floorWrong += l.label(v, u) != 0;
        if (floorHeight(p.x(), p.y()) > 0.04) {  // beyond one plane's 2.5 cm band
          ++risenPx;
          risenWrong += l.label(v, u) != 0;
        }
      } else if (p.z() > 0.04 && p.z() < 0.06) {
        ++lowBoxPx;
        lowBoxWrong += l.label(v, u) == 0;
      }
    }
  ASSERT_GT(risenPx, 100);  // the scene has floor that one plane would call obstacle
  ASSERT_GT(lowBoxPx, 50);
  EXPECT_LT(risenWrong, risenPx / 20);
  EXPECT_LT(floorWrong, floorPx / 50);
  EXPECT_LT(lowBoxWrong, lowBoxPx / 10);
  EXPECT_EQ(l.label(70, 30), 255);  // the tall box
}
