// Seed 002 detectors on rendered forward-motion sequences: a floor with grout
// and a painted shadow moves as the homography predicts (no obstacle); boxes,
// including one wearing the floor's own texture, do not (obstacle); frames
// without a usable pair give neutral evidence.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <memory>

#include <opencv2/imgcodecs.hpp>

#include "sightline/perception/two_frame/region_disparity_detector.hpp"
#include "sightline/perception/two_frame/warp_subtract_detector.hpp"
#include "test_seed002_scene.hpp"

using namespace sightline;

namespace {

struct Rig {
  CameraModel cam = test2f::camera(320, 240, true);
  AnalyticGroundModel ground{cam};
  ParamTable table;
  std::unique_ptr<ParamValues> values;
  Rig() {
    table.add(WarpSubtractDetector::params());
    table.add(RegionDisparityDetector::params());
    values = std::make_unique<ParamValues>(&table);
  }
  void set(const std::string& k, double v) {
    const std::string e = values->set(k, v);
    if (!e.empty()) throw std::runtime_error(e);
  }
};

struct Outcome {
  Evidence ev;
  cv::Mat1b label;      // test2f::kLabel*
  cv::Mat1b box;        // 255 on box pixels
  cv::Mat1b floorSeen;  // floor pixels within 1.5 m (the region the detectors must get right)
};

// Drives 15 mm per frame (0.45 m/s at 30 fps) for `frames` frames; the
// detector sees odometry `noise_m` / `noise_rad` (random walk) off the truth.
Outcome runSequence(Detector& det, Rig& rig, const test2f::Scene& scene, int frames, double noise_m = 0,
                    double noise_rad = 0, bool withPose = true) {
  Outcome o;
  cv::RNG rng(3);
  Pose2D odo{0, 0, 0};
  for (int i = 0; i < frames; ++i) {
    const Pose2D truth{0.015 * i, 0.002 * i, 0.001 * i};
    if (i > 0) {
      odo.x_m += 0.015 * std::cos(odo.theta_rad) + rng.gaussian(noise_m + 1e-12);
      odo.y_m += 0.002 + rng.gaussian(noise_m + 1e-12);
      odo.theta_rad += 0.001 + rng.gaussian(noise_rad + 1e-12);
    }
    Frame f;
    cv::Mat3b img;
    test2f::render(scene, rig.cam, truth, img, o.label, 1.5, i + 1);
    f.image = img;
    f.seq = static_cast<uint64_t>(i);
    f.t_s = i / 30.0;
    if (withPose) f.odomPose = noise_m > 0 || noise_rad > 0 ? odo : truth;
    DetectorInput in;
    in.frame = &f;
    in.ground = &rig.ground;
    in.params = rig.values.get();
    det.detect(in, o.ev);
  }
  o.box = o.label == test2f::kLabelBox;
  if (const char* dump = std::getenv("SEED002_DUMP")) {
    cv::imwrite(std::string(dump) + "/" + det.name() + "_evidence.png", o.ev.map * 255);
    cv::imwrite(std::string(dump) + "/" + det.name() + "_label.png", o.label);
  }
  o.floorSeen.create(o.label.size());
  for (int v = 0; v < o.label.rows; ++v)
    for (int u = 0; u < o.label.cols; ++u) {
      const auto fp = rig.ground.pixelToFloor(u, v);
      o.floorSeen(v, u) = (o.label(v, u) == 0 && fp && fp->range_m() < 1.5) ? 255 : 0;
    }
  return o;
}

double fractionAbove(const cv::Mat1f& map, const cv::Mat1b& mask, float t) {
  int n = 0, hit = 0;
  for (int v = 0; v < map.rows; ++v)
    for (int u = 0; u < map.cols; ++u)
      if (mask(v, u)) {
        ++n;
        hit += map(v, u) > t;
      }
  return n ? static_cast<double>(hit) / n : -1.0;
}

test2f::Scene shadowFloor() {
  test2f::Scene s;
  s.floor.shadow = true;
  return s;
}

test2f::Scene withBox(bool floorLike) {
  test2f::Scene s;
  s.floor.shadow = true;
  s.boxes.push_back({{0.55, -0.12, 0}, {0.75, 0.12, 0.25}, floorLike, {40, 60, 200}});
  return s;
}

}  // namespace

TEST(Seed002WarpSubtract, NeutralWithoutAUsablePair) {
  Rig rig;
  WarpSubtractDetector det;
  const auto scene = withBox(false);
  // No odometry at all.
  Outcome o = runSequence(det, rig, scene, 6, 0, 0, false);
  EXPECT_EQ(cv::countNonZero(o.ev.map), 0);
  EXPECT_EQ(o.ev.diagnostics.at("neutral_no_odometry"), 1);
  // First frame.
  det.reset();
  o = runSequence(det, rig, scene, 1);
  EXPECT_EQ(cv::countNonZero(o.ev.map), 0);
  EXPECT_EQ(o.ev.diagnostics.at("neutral_first_frame"), 1);
  // Three frames: 30 mm is below the 50 mm minimum baseline.
  det.reset();
  o = runSequence(det, rig, scene, 3);
  EXPECT_EQ(cv::countNonZero(o.ev.map), 0);
  EXPECT_EQ(o.ev.diagnostics.at("pair_status"), static_cast<double>(two_frame::PairStatus::Stopped));
}

TEST(Seed002WarpSubtract, ShadowAndGroutOnTheFloorAreNotObstaclesAndABoxIs) {
  Rig rig;
  WarpSubtractDetector det;
  Outcome o = runSequence(det, rig, shadowFloor(), 7);
  ASSERT_EQ(o.ev.diagnostics.at("pair_status"), 0);
  EXPECT_GE(o.ev.diagnostics.at("pair_baseline_mm"), 50);
  EXPECT_LE(o.ev.diagnostics.at("pair_baseline_mm"), 100);
  EXPECT_LT(fractionAbove(o.ev.map, o.floorSeen, 0.5f), 0.01);
  det.reset();
  o = runSequence(det, rig, withBox(false), 7);
  // An untextured box differs from its warped self only at its edges (seed
  // 002: "it needs sufficient texture"); measured 4.4 % of its pixels.
  const double boxHit = fractionAbove(o.ev.map, o.box, 0.5f), floorHit = fractionAbove(o.ev.map, o.floorSeen, 0.5f);
  EXPECT_GT(boxHit, 0.02);
  EXPECT_GT(boxHit, 4 * floorHit);
  EXPECT_LT(floorHit, 0.02);
}

TEST(Seed002RegionDisparity, NeutralWithoutOdometry) {
  Rig rig;
  RegionDisparityDetector det;
  Outcome o = runSequence(det, rig, withBox(false), 6, 0, 0, false);
  EXPECT_EQ(cv::countNonZero(o.ev.map), 0);
  EXPECT_EQ(o.ev.diagnostics.at("neutral_no_odometry"), 1);
  EXPECT_EQ(det.segmentation().count, 0);
}

TEST(Seed002RegionDisparity, ShadowedGroutFloorIsFloor) {
  Rig rig;
  RegionDisparityDetector det;
  Outcome o = runSequence(det, rig, shadowFloor(), 7);
  ASSERT_EQ(o.ev.diagnostics.at("pair_status"), 0);
  EXPECT_GT(o.ev.diagnostics.at("floor_regions"), 0);
  EXPECT_LT(fractionAbove(o.ev.map, o.floorSeen, 0.75f), 0.03);
}

TEST(Seed002RegionDisparity, BoxIsObstacleEvenWhenItWearsTheFloorsColours) {
  for (bool floorLike : {false, true}) {
    Rig rig;
    RegionDisparityDetector det;
    Outcome o = runSequence(det, rig, withBox(floorLike), 7);
    ASSERT_EQ(o.ev.diagnostics.at("pair_status"), 0);
    EXPECT_GT(fractionAbove(o.ev.map, o.box, 0.75f), 0.5) << "floorLike=" << floorLike;
    // Measured 6 % (coloured box) and 9 % (floor-like box) of the floor within
    // 1.5 m: regions next to the box and behind it (occluded in the reference).
    EXPECT_LT(fractionAbove(o.ev.map, o.floorSeen, 0.75f), 0.15) << "floorLike=" << floorLike;
  }
}

TEST(Seed002RegionDisparity, RefinementAbsorbsOdometryNoise) {
  // 2 mm and 0.3 deg per frame random walk on the odometry (far more than the
  // simulator's 2 %): with the planar refinement the floor stays floor.
  Rig rig;
  RegionDisparityDetector det;
  Outcome o = runSequence(det, rig, shadowFloor(), 7, 0.002, 0.3 * M_PI / 180);
  ASSERT_EQ(o.ev.diagnostics.at("pair_status"), 0);
  EXPECT_EQ(o.ev.diagnostics.at("refined"), 1);
  EXPECT_GT(o.ev.diagnostics.at("refine_correction_px"), 0.0);
  const double refined = fractionAbove(o.ev.map, o.floorSeen, 0.75f);
  EXPECT_LT(refined, 0.03);
  rig.set("region_disparity.refine", 0);
  det.reset();
  o = runSequence(det, rig, shadowFloor(), 7, 0.002, 0.3 * M_PI / 180);
  const double raw = fractionAbove(o.ev.map, o.floorSeen, 0.75f);
  std::printf("[seed002] floor called obstacle with noisy odometry: %.3f refined, %.3f unrefined\n", refined, raw);
  EXPECT_LE(refined, raw);
}
