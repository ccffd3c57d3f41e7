// Li's four parallel laser pointers in the simulator (seed 001): beams cast
// against the world, spots drawn after rendering and found again within a
// pixel of where the hit points project; the scenario JSON fields; the
// ceiling camera's calibration refusing a tile it cannot see.
#include <gtest/gtest.h>

#include <string>

#include "sightline/sim/ceiling_camera.hpp"
#include "sightline/sim/laser_rig.hpp"
#include "sightline/sim/renderer.hpp"
#include "sightline/sim/simulation.hpp"

using namespace sightline;
using namespace sightline::sim;

namespace {

Scenario rigScenario(bool enabled) {
  Scenario s;
  s.camera = CameraModel::withFov(640, 480, 56, Mount{0.5, 17, 0, 0, 0.10, 0});
  Wall w;
  w.a = {6, -3}, w.b = {6, 3};
  s.world.walls.push_back(w);
  s.laserRig.enabled = enabled;
  return s;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(LaserRig, RaysMeetTheNearestSurfaceWithItsNormal) {
  World w;
  Box b;
  b.centre = {2.0, 0.0}, b.sx_m = 0.2, b.sy_m = 0.4, b.sz_m = 0.3;
  w.boxes.push_back(b);
  Ball ball;
  ball.centre = {1.0, 1.0}, ball.radius_m = 0.1;
  w.balls.push_back(ball);
  Cylinder c;
  c.centre = {-1, 0}, c.radius_m = 0.2, c.height_m = 0.4;
  w.cylinders.push_back(c);
  const auto box = castRay(w, {}, {0, 0, 0.1}, {1, 0, 0});
  ASSERT_TRUE(box);
  EXPECT_NEAR(box->point.x(), 1.9, 1e-9);
  EXPECT_NEAR(box->normal.x(), -1.0, 1e-9);
  const auto floor = castRay(w, {}, {0, 0, 0.5}, Eigen::Vector3d(1, 0, -1).normalized());
  ASSERT_TRUE(floor);
  EXPECT_NEAR(floor->point.x(), 0.5, 1e-9);
  EXPECT_NEAR(floor->normal.z(), 1.0, 1e-9);
  const auto sphere = castRay(w, {}, {1.0, 0.0, 0.1}, {0, 1, 0});
  ASSERT_TRUE(sphere);
  EXPECT_NEAR(sphere->point.y(), 0.9, 1e-9);
  const auto cap = castRay(w, {}, {-1.05, 0, 2.0}, {0, 0, -1});  // from above: the cylinder's top
  ASSERT_TRUE(cap);
  EXPECT_NEAR(cap->point.z(), 0.4, 1e-9);
  EXPECT_FALSE(castRay(w, {}, {0, 0, 0.1}, {0, 0, 1}));  // up into the sky
}

TEST(LaserRig, TheSimulationDrawsFourSpotsWhereTheBeamsMeetTheFloor) {
  const Scenario s = rigScenario(true);
  Simulation sim(s, 3);
  const Frame f = sim.renderFrame();
  const auto truth = laserSpots(s.world, s.camera, s.laserRig, s.start);
  const FourSpotSearch found = findFourSpots(f.image, rigRois(s.camera, s.laserRig));
  ASSERT_TRUE(found.spots) << found.error;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(truth[i].visible) << i;
    EXPECT_NEAR(truth[i].hit->point.z(), 0.0, 1e-9);
    EXPECT_NEAR(truth[i].hit->point.x(), s.laserRig.floorSpot(i)->x(), 1e-9);
    EXPECT_LT((found.spots->px[i] - truth[i].pixel).norm(), 1.0) << "spot " << i;
  }
  // Without the rig the same frame has no spots, and the finder says so.
  Simulation dark(rigScenario(false), 3);
  const FourSpotSearch none = findFourSpots(dark.renderFrame().image, rigRois(s.camera, s.laserRig));
  EXPECT_FALSE(none.spots);
  EXPECT_TRUE(contains(none.error, "found 0 of 4")) << none.error;
}

TEST(LaserRig, OnAWallFacingTheRigTheSpotsFormTheRigsRectangle) {
  Scenario s = rigScenario(true);
  Wall near;
  near.a = {0.7, -1}, near.b = {0.7, 1}, near.height_m = 1.0;
  s.world.walls.push_back(near);
  const auto spots = laserSpots(s.world, s.camera, s.laserRig, s.start);
  cv::Mat3b img;
  Renderer(s.world, s.camera).renderImage(s.start, img, 1);
  drawLaserSpots(img, s.world, s.camera, s.laserRig, s.start);
  for (const LaserSpot& sp : spots) {
    ASSERT_TRUE(sp.hit && sp.visible) << sp.beam;
    EXPECT_NEAR(sp.hit->point.x(), 0.7, 1e-9);
    const SpotResult r = findSpot(img, cv::Rect(static_cast<int>(sp.pixel.x()) - 15, static_cast<int>(sp.pixel.y()) - 15, 31, 31));
    ASSERT_TRUE(r.centre) << r.error;
    EXPECT_LT((*r.centre - sp.pixel).norm(), 1.0);
  }
  // Parallel beams: the left and right spots are the rig's spacing apart on the wall.
  EXPECT_NEAR((spots[0].hit->point - spots[2].hit->point).norm(), s.laserRig.spacing_m, 1e-9);
  EXPECT_NEAR(spots[1].hit->point.z() - spots[0].hit->point.z(), s.laserRig.zHigh_m - s.laserRig.zLow_m, 1e-9);
}

TEST(LaserRig, ScenarioJsonCarriesTheRigAndTheOverheadCamera) {
  const std::string text = R"({"laser_rig": {"spacing_m": 0.3, "pitch_deg": 12, "z_low_m": 0.2, "z_high_m": 0.35},
    "overhead_camera": {"x_m": 2, "y_m": -1, "height_m": 2.5, "pitch_deg": 50, "tile_x_m": 3, "tile_width_m": 0.5}})";
  std::string err;
  const auto s = parseScenarioJson(text, err);
  ASSERT_TRUE(s) << err;
  EXPECT_TRUE(s->laserRig.enabled);
  EXPECT_DOUBLE_EQ(s->laserRig.spacing_m, 0.3);
  EXPECT_TRUE(s->overhead.enabled);
  EXPECT_DOUBLE_EQ(s->overhead.camera.mount.height_m, 2.5);
  const auto again = parseScenarioJson(scenarioToJson(*s), err);
  ASSERT_TRUE(again) << err;
  EXPECT_EQ(again->laserRig, s->laserRig);
  EXPECT_EQ(again->overhead.camera.mount, s->overhead.camera.mount);
  EXPECT_DOUBLE_EQ(again->overhead.tileWidth_m, 0.5);
  EXPECT_FALSE(parseScenarioJson("{}", err)->laserRig.enabled);

  EXPECT_FALSE(parseScenarioJson(R"({"laser_rig": {"z_low_m": 0.5, "z_high_m": 0.3}})", err));
  EXPECT_TRUE(contains(err, "z_low_m < z_high_m")) << err;
  EXPECT_FALSE(parseScenarioJson(R"({"laser_rig": {"pitch_deg": 0}})", err));
  EXPECT_TRUE(contains(err, "laser_rig.pitch_deg")) << err;
  EXPECT_FALSE(parseScenarioJson(R"({"laser_rig": {"spacing": 0.2}})", err));
  EXPECT_TRUE(contains(err, "unknown field laser_rig.spacing")) << err;
  EXPECT_FALSE(parseScenarioJson(R"({"overhead_camera": {"pitch_deg": 120}})", err));
  EXPECT_TRUE(contains(err, "overhead_camera.pitch_deg")) << err;
}

TEST(CeilingCamera, ATileOutOfViewIsAClearFailure) {
  OverheadCamera oc;
  oc.enabled = true;
  oc.camera = CameraModel::withFov(320, 240, 60, Mount{2.8, 45, 0, 0, 0, 0});
  oc.tileX_m = -3.0;  // behind the camera
  World w;
  const CeilingCalibration cal = calibrateCeiling(renderOverhead(w, oc, std::nullopt, 0), oc);
  EXPECT_FALSE(cal.mibdm);
  EXPECT_TRUE(contains(cal.error, "found 0 of 4")) << cal.error;
  const ArenaFix fix = locateRobot(renderOverhead(w, oc, Pose2D{3, 0, 0}, 0.12), cal, oc);
  EXPECT_FALSE(fix.arena);
  EXPECT_FALSE(fix.error.empty());
}
