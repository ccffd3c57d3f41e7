// The renderer shades the floor four pixels at a time (render_lanes.hpp); the
// per-pixel path is kept as the reference. Both must give the same image and
// ground truth bit for bit, for every floor texture, with objects, shadows,
// moving obstacles (their shadow patches), sensor noise and a turned robot.
#include <gtest/gtest.h>

#include "sightline/sim/renderer.hpp"
#include "sightline/sim/world.hpp"

using namespace sightline;
using namespace sightline::sim;

namespace {

CameraModel smallCamera(const CameraModel& c) {
  CameraModel s = c;  // half size keeps the test quick; still many tiles
  s.width = c.width / 2, s.height = c.height / 2;
  s.fx /= 2, s.fy /= 2, s.cx = (c.cx + 0.5) / 2 - 0.5, s.cy = (c.cy + 0.5) / 2 - 0.5;
  return s;
}

// Renders `world` from a few poses both ways; returns how many floor pixels were compared.
int expectSameBothWays(const World& world, const CameraModel& cam, const Pose2D& start, const std::string& what) {
  Renderer fast(world, cam), reference(world, cam);
  reference.setScalarReference(true);
  std::vector<MoverPose> movers = MovingObstacles(world).poses();
  for (auto& p : movers) p.centre.x() += 0.2, p.heading_rad += 0.3;
  int floorPixels = 0;
  for (int k = 0; k < 3; ++k) {
    Pose2D pose = start;
    pose.x_m += 0.37 * k, pose.y_m -= 0.11 * k, pose.theta_rad += 0.45 * k;
    RenderOutput a, b;
    fast.render(pose, a, 11 + k, movers);
    reference.render(pose, b, 11 + k, movers);
    EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0) << what << " pose " << k;
    EXPECT_EQ(cv::norm(a.label, b.label, cv::NORM_INF), 0.0) << what << " pose " << k;
    EXPECT_EQ(cv::norm(a.depth_m, b.depth_m, cv::NORM_INF), 0.0) << what << " pose " << k;
    EXPECT_EQ(cv::norm(a.objectId, b.objectId, cv::NORM_INF), 0.0) << what << " pose " << k;
    cv::Mat3b image;
    fast.renderImage(pose, image, 11 + k, movers);
    EXPECT_EQ(cv::norm(image, b.image, cv::NORM_INF), 0.0) << what << " image-only, pose " << k;
    floorPixels += cv::countNonZero(b.label == 0);
  }
  return floorPixels;
}

}  // namespace

TEST(RendererLanes, everyBuiltinTextureAndMovers_fourPixelFloorEqualsPerPixelReference) {
  for (const char* name : {"corridor", "office", "carpet", "shadows", "walker", "ball-crossing", "dim"}) {
    const auto s = builtinScenario(name);
    ASSERT_TRUE(s.has_value()) << name;
    EXPECT_GT(expectSameBothWays(s->world, smallCamera(s->camera), s->start, name), 10000) << name;
  }
}

TEST(RendererLanes, checkerAndNarrowFootprints_fourPixelFloorEqualsPerPixelReference) {
  const Scenario s = *builtinScenario("corridor");
  World w = s.world;
  w.floor.texture = FloorTexture::Checker;
  expectSameBothWays(w, smallCamera(s.camera), s.start, "checker");
  // A fine texture scale and a full-size camera: the texture's octaves switch on
  // and off inside four-pixel groups.
  for (FloorTexture t : {FloorTexture::Tiles, FloorTexture::Carpet, FloorTexture::Pattern, FloorTexture::Plain}) {
    w.floor.texture = t;
    w.floor.scale_m = 0.02;
    expectSameBothWays(w, s.camera, s.start, std::string("fine ") + floorTextureName(t));
  }
}

TEST(RendererLanes, randomRooms_fourPixelFloorEqualsPerPixelReference) {
  for (std::uint64_t seed : {1u, 5u, 9u}) {
    const Scenario s = randomScenario(seed);
    expectSameBothWays(s.world, smallCamera(s.camera), s.start, "random:" + std::to_string(seed));
  }
}

// A camera standing still: the noise-free image once, then only the noise per
// frame. The two steps must give renderImage()'s pixels for any seed.
TEST(RendererLanes, radianceThenExpose_equalsRenderImage_forEverySeed) {
  for (const char* name : {"corridor", "carpet", "walker", "dim"}) {
    const auto s = builtinScenario(name);
    ASSERT_TRUE(s.has_value()) << name;
    const CameraModel cam = smallCamera(s->camera);
    Renderer r(s->world, cam);
    std::vector<MoverPose> movers = MovingObstacles(s->world).poses();
    for (auto& p : movers) p.centre.x() += 0.2;
    cv::Mat3f radiance;
    r.renderRadiance(s->start, radiance, movers);
    ASSERT_EQ(radiance.rows, cam.height);
    for (std::uint64_t seed : {1u, 2u, 977u}) {
      cv::Mat3b direct, exposed;
      r.renderImage(s->start, direct, seed, movers);
      r.expose(radiance, exposed, seed);
      EXPECT_EQ(cv::norm(direct, exposed, cv::NORM_INF), 0.0) << name << " seed " << seed;
    }
  }
  const auto s = builtinScenario("corridor");
  Renderer r(s->world, s->camera);
  cv::Mat3f wrong(10, 10);
  cv::Mat3b image;
  EXPECT_THROW(r.expose(wrong, image, 1), std::invalid_argument);
}
