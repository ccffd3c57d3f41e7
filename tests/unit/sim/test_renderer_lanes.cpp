// The renderer shades the floor eight pixels at a time where the CPU has AVX2
// (render_avx2.cpp), four at a time otherwise (render_lanes.hpp); the per-pixel
// path is kept as the reference. All must give the same image and ground truth
// bit for bit, for every floor texture, with objects, shadows, moving obstacles
// (their shadow patches), sensor noise and a turned robot.
#include <gtest/gtest.h>

#include <random>

#include "../../../core/src/sim/render_avx2.hpp"
#include "../../../core/src/sim/render_floor.hpp"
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

// Runs `body` with the eight-lane path allowed or not, restoring it after.
template <typename Body>
void withAvx2(bool on, Body body) {
  render::allowRendererAvx2(on);
  body();
  render::allowRendererAvx2(true);
}

}  // namespace

TEST(RendererLanes, everyBuiltinTextureAndMovers_fourPixelFloorEqualsPerPixelReference) {
  for (const char* name : {"corridor", "office", "carpet", "shadows", "walker", "ball-crossing", "dim", "table-legs"}) {
    const auto s = builtinScenario(name);
    ASSERT_TRUE(s.has_value()) << name;
    EXPECT_GT(expectSameBothWays(s->world, smallCamera(s->camera), s->start, name), 10000) << name;
  }
}

// On an AVX2 CPU the test above runs the eight-lane path; the four-lane one
// (what a CPU without AVX2 runs) must stay bit-identical too.
TEST(RendererLanes, withoutAvx2_fourPixelFloorStillEqualsPerPixelReference) {
  withAvx2(false, [] {
    for (const char* name : {"corridor", "carpet", "walker", "ball-crossing"}) {
      const auto s = builtinScenario(name);
      ASSERT_TRUE(s.has_value()) << name;
      EXPECT_GT(expectSameBothWays(s->world, smallCamera(s->camera), s->start, name), 10000) << name;
    }
    const Scenario s = *builtinScenario("corridor");
    World w = s.world;
    w.floor.scale_m = 0.02;
    for (FloorTexture t : {FloorTexture::Checker, FloorTexture::Pattern, FloorTexture::Plain}) {
      w.floor.texture = t;
      expectSameBothWays(w, s.camera, s.start, std::string("fine, four lanes ") + floorTextureName(t));
    }
  });
}

// The eight-lane texture and light map against the per-pixel formulas on random
// floor points, footprints from zero (the narrow-pulse branch) to wide (octaves
// faded out), lattice wrap-round included.
TEST(RendererLanes, randomFloorPoints_eightLaneTextureEqualsPerPixelFormula) {
  const Scenario s = *builtinScenario("shadows");  // a light map with shadows
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> pos(-12.f, 12.f), far(-300.f, 300.f), unit(0.f, 1.f);
  for (FloorTexture t : {FloorTexture::Plain, FloorTexture::Tiles, FloorTexture::Checker, FloorTexture::Carpet,
                         FloorTexture::Pattern}) {
    Renderer::Impl m;
    m.world = s.world;
    m.world.floor.texture = t;
    m.world.floor.scale_m = t == FloorTexture::Carpet ? 0.05 : 0.3;
    m.invScale = static_cast<float>(1.0 / m.world.floor.scale_m);
    m.buildPrims();
    m.buildLightMap();
    ASSERT_NE(m.lightData, nullptr);
    const int n = 4001;  // not a multiple of 8: the last chunk is partial
    std::vector<float> x(n), y(n), w(n), r(n), g(n), b(n);
    for (int k = 0; k < n; ++k) {
      x[k] = k % 5 == 0 ? far(rng) : pos(rng), y[k] = k % 7 == 0 ? far(rng) : pos(rng);
      const float e = unit(rng);
      w[k] = k % 9 == 0 ? 0.f : (k % 9 == 1 ? 5e-5f : 1e-5f * std::pow(1e5f, e));
    }
    if (!render::floorColoursAvx2(m, x.data(), y.data(), w.data(), n, r.data(), g.data(), b.data()))
      GTEST_SKIP() << "no AVX2 on this CPU";
    int differ = 0;
    for (int k = 0; k < n; ++k) {
      cv::Vec3f want;
      switch (t) {
        case FloorTexture::Plain: want = m.floorTexture<FloorTexture::Plain>(x[k], y[k], w[k]); break;
        case FloorTexture::Tiles: want = m.floorTexture<FloorTexture::Tiles>(x[k], y[k], w[k]); break;
        case FloorTexture::Checker: want = m.floorTexture<FloorTexture::Checker>(x[k], y[k], w[k]); break;
        case FloorTexture::Carpet: want = m.floorTexture<FloorTexture::Carpet>(x[k], y[k], w[k]); break;
        case FloorTexture::Pattern: want = m.floorTexture<FloorTexture::Pattern>(x[k], y[k], w[k]); break;
      }
      want *= m.floorLight(x[k], y[k]);
      // Bits, not values: memcmp also tells -0 from 0.
      const float got[3] = {r[k], g[k], b[k]};
      if (std::memcmp(got, want.val, sizeof got) != 0) ++differ;
    }
    EXPECT_EQ(differ, 0) << floorTextureName(t);
  }
}

// The eight-pixel byte store against the per-pixel formula on random colours
// (out of range included: clamped), vignetting and noise.
TEST(RendererLanes, randomColours_eightPixelStoreEqualsPerPixelFormula) {
  if (!render::rendererAvx2()) GTEST_SKIP() << "no AVX2 on this CPU";
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> colour(-0.2f, 1.3f), vig(0.3f, 1.f);
  std::uniform_int_distribution<int> noise(-127, 127);
  for (const float scale : {0.f, 0.25f, 1.f, 3.f}) {
    const int n = 61;
    std::vector<float> col(3 * n), vg(n);
    std::vector<std::int8_t> nz(3 * n);
    for (float& c : col) c = colour(rng);
    for (float& v : vg) v = vig(rng);
    for (auto& z : nz) z = static_cast<std::int8_t>(noise(rng));
    std::vector<cv::Vec3b> px(n, cv::Vec3b(7, 7, 7));
    const int done = render::storeRowAvx2(col.data(), vg.data(), nz.data(), scale, n, px.data());
    ASSERT_EQ(done, 56);
    for (int k = 0; k < done; ++k)
      for (int ch = 0; ch < 3; ++ch) {
        const float v = col[3 * k + ch] * (vg[k] * 255.f) + nz[3 * k + ch] * scale + 0.5f;
        EXPECT_EQ(px[k][ch], static_cast<std::uint8_t>(std::clamp(v, 0.f, 255.f))) << "pixel " << k << " ch " << ch;
      }
    EXPECT_EQ(px[done], cv::Vec3b(7, 7, 7));  // the rest is the caller's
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
