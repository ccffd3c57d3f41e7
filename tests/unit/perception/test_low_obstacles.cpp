// Low obstacles on a patterned floor (issue 10, the low-clutter scenario): a
// 1 cm cable is as high as the robot cannot drive over, and its shaded side
// has about the colour of the floor's grout. Found in closed loop: after the
// robot had driven over the grout (colour.driven_over_m) the colour model
// called the cable's side "grout" and the flat-run filter then dropped its lit
// top as too low to stand up: the robot drove into the cable 51 times an hour.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "scene.hpp"
#include "sightline/perception/segmenter.hpp"
#include "sightline/sim/renderer.hpp"
#include "sightline/sim/world.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

// The closed loop's camera (the built-in one at 320 x 240).
CameraModel closedLoopCamera() {
  CameraModel c = sim::defaultSimCamera();
  CameraModel s = CameraModel::withFov(320, 240, 70.0, c.mount);
  s.dist = c.dist;
  return s;
}

// low-clutter's room and tiled floor with one box only: `cable` across the
// robot's path 1.5 m ahead (yawed 15 degrees, as the scenario's cables).
sim::World floorWith(const sim::Box& cable) {
  std::string err;
  const auto sc = sim::loadScenario("low-clutter", err);
  EXPECT_TRUE(sc) << err;
  sim::World w = sc->world;
  w.balls.clear();
  w.boxes = {cable};
  return w;
}

sim::Box cableAt(double x_m, double height_m, cv::Vec3f bgr) {
  sim::Box b;
  b.centre = {x_m, 0.0};
  b.sx_m = 0.010;
  b.sy_m = 1.2;
  b.sz_m = height_m;
  b.yaw_rad = 15.0 * M_PI / 180.0;
  b.colour = bgr;
  return b;
}

constexpr double kStart_m = -0.6;  // the grout is learned before the cable comes within 1 m

struct Approach {
  int framesSeen = 0;
  double foundShare = 0;      // of the cable's columns, mean over the frames it is in range
  double rangeError_m = 0;    // mean |contact range - true base range| over the columns found
  double falseShare = 0;      // of all columns, hits nearer than the cable's base (grout taken for obstacle)
  double groutWidth_m = 0;    // the driven-over colour's measured stroke width at the end
};

// Drives straight at 0.5 m/s (30 frames/s) from kStart_m toward the cable at
// x = 1.5 m: the first metre is over the grout (learned as floor after 0.5 m),
// then the cable's base comes from 1.0 m to 0.3 m in front of the camera; the
// default parameters throughout.
Approach approach(const sim::Box& cable) {
  const sim::World world = floorWith(cable);
  const CameraModel cam = closedLoopCamera();
  const AnalyticGroundModel ground(cam);
  sim::Renderer renderer(world, cam);
  PerceptionParams p;
  ObstacleSegmenter seg;
  SegmentationResult r;
  sim::RenderOutput out;
  const std::uint16_t cableId = static_cast<std::uint16_t>(world.walls.size() + 1);
  Approach a;
  double found = 0, falseHits = 0, errSum = 0;
  int foundCols = 0;
  const double step = 0.5 / 30;
  for (int i = 0; kStart_m + i * step <= 1.5 - 0.08 - 0.3; ++i) {
    const Pose2D pose{kStart_m + i * step, 0.0, 0.0};
    renderer.render(pose, out, static_cast<std::uint64_t>(i + 1));
    Frame f;
    f.image = out.image;
    f.odomPose = pose;
    f.t_s = i / 30.0;
    f.seq = static_cast<std::uint64_t>(i);
    seg.process(f, ground, p.values, r);
    // The cable's base per column: its lowest pixel (the renderer's object ids).
    std::vector<int> base(static_cast<size_t>(cam.width), -1);
    for (int v = 0; v < cam.height; ++v)
      for (int u = 0; u < cam.width; ++u)
        if (out.objectId(v, u) == cableId) base[static_cast<size_t>(u)] = v;
    const double ahead = 1.5 - pose.x_m - cam.mount.x_m;  // camera to the cable's centre line
    if (ahead > 1.0) continue;
    int cols = 0, hit = 0, nearer = 0;
    for (const FloorContact& c : r.contacts) {
      const int b = base[static_cast<size_t>(c.column)];
      const bool crosses = b >= 0 && b < cam.height - 2;  // (a base at the image's edge may lie below it)
      const double truth = crosses ? ground.floorAtPixel(c.column, b).range_m() : ahead;
      const double tolerance = 0.05 + 0.1 * truth;
      nearer += c.hit && c.range_m() < truth - tolerance;  // obstacle where there is only floor
      if (!crosses) continue;
      ++cols;
      if (c.hit && std::abs(c.range_m() - truth) < tolerance) {
        ++hit;
        errSum += std::abs(c.range_m() - truth);
        ++foundCols;
      }
    }
    if (cols < 20) continue;
    ++a.framesSeen;
    found += static_cast<double>(hit) / cols;
    falseHits += static_cast<double>(nearer) / static_cast<double>(r.contacts.size());
  }
  if (a.framesSeen > 0) {
    a.foundShare = found / a.framesSeen;
    a.falseShare = falseHits / a.framesSeen;
  }
  if (foundCols > 0) a.rangeError_m = errSum / foundCols;
  for (const auto& [name, e] : r.evidence)
    if (name == "colour" && e.diagnostics.count("driven_over_width_m"))
      a.groutWidth_m = e.diagnostics.at("driven_over_width_m");
  return a;
}

const cv::Vec3f kWhite{0.88f, 0.90f, 0.90f}, kBlack{0.08f, 0.08f, 0.08f};

}  // namespace

TEST(LowObstacles, whiteCableOneCentimetreHigh_isAContactAtItsBase_afterTheGroutWasLearned) {
  const Approach a = approach(cableAt(1.5, 0.010, kWhite));
  ASSERT_GT(a.framesSeen, 30);
  EXPECT_NEAR(a.groutWidth_m, 0.0105, 0.003) << "the tiles' grout is 1.05 cm wide";
  // (0.16 when the grout colour took in the cable's side; 0.51 with the default 1 cm
  // flat-run height, which drops the cable's nearer half as just too low.)
  EXPECT_GT(a.foundShare, 0.4) << "the cable's columns with a contact at its base";
  EXPECT_LT(a.rangeError_m, 0.04);
  EXPECT_LT(a.falseShare, 0.02) << "the grout stays floor";
}

// A black cable's side is darker than the grout: it was found before (0.85) and must stay found.
TEST(LowObstacles, blackCable_isFoundToo) {
  const Approach a = approach(cableAt(1.5, 0.010, kBlack));
  ASSERT_GT(a.framesSeen, 30);
  EXPECT_GT(a.foundShare, 0.7);
  EXPECT_LT(a.falseShare, 0.02);
}

// The grout itself must stay floor: with the cable flattened to 1 mm (tape the
// robot drives over) the same drive finds (almost) nothing.
TEST(LowObstacles, tapeOneMillimetreHigh_staysFloor) {
  const Approach a = approach(cableAt(1.5, 0.001, kWhite));
  ASSERT_GT(a.framesSeen, 30);
  EXPECT_LT(a.foundShare, 0.2);
  EXPECT_LT(a.falseShare, 0.02);
}
