#include <gtest/gtest.h>

#include <cmath>

#include "sightline/sim/renderer.hpp"
#include "sightline/sim/world.hpp"

using namespace sightline;
using namespace sightline::sim;

namespace {

World emptyWorld() {
  World w;
  w.noiseSigma = 0;
  w.floor.texture = FloorTexture::Plain;
  return w;
}

// Expected z-depth (along the optical axis) of a robot-frame point.
double zDepth(const CameraModel& cam, const Eigen::Vector3d& pRobot) {
  return (cam.robotFromCamera().transpose() * (pRobot - cam.positionInRobot())).z();
}

struct Px {
  int u, v;
};
Px pixelOf(const CameraModel& cam, const Eigen::Vector3d& pRobot) {
  const auto p = cam.projectRobot(pRobot);
  EXPECT_TRUE(p.has_value());
  return {static_cast<int>(std::lround(p->x())), static_cast<int>(std::lround(p->y()))};
}

}  // namespace

TEST(Renderer, floorOnly_labelsFloorBelowHorizon_depthMatchesAnalyticFloor) {
  const CameraModel cam = defaultSimCamera();
  Renderer r(emptyWorld(), cam);
  RenderOutput out;
  r.render({}, out);
  ASSERT_EQ(out.image.cols, cam.width);
  ASSERT_EQ(out.image.rows, cam.height);
  const Eigen::Vector3d axis = cam.robotFromCamera().col(2);
  int floorChecked = 0, skyChecked = 0;
  for (int v = 0; v < cam.height; v += 13)
    for (int u = 0; u < cam.width; u += 17) {
      const Eigen::Vector3d ray = cam.rayInRobot({double(u), double(v)});
      if (ray.z() < -0.01) {
        const double t = cam.mount.height_m / -ray.z();
        EXPECT_EQ(out.label(v, u), 0) << u << "," << v;
        EXPECT_NEAR(out.depth_m(v, u), t * ray.dot(axis), 1e-4 * t) << u << "," << v;
        EXPECT_EQ(out.objectId(v, u), 0);
        ++floorChecked;
      } else if (ray.z() > 0.01) {
        EXPECT_EQ(out.label(v, u), 255) << u << "," << v;
        EXPECT_EQ(out.depth_m(v, u), 0.f);
        ++skyChecked;
      }
    }
  EXPECT_GT(floorChecked, 500);
  EXPECT_GT(skyChecked, 5);  // the default camera sees the horizon near the top
}

TEST(Renderer, box_appearsWhereProjectRobotPutsIt_withDepthWithin1cm) {
  const CameraModel cam = defaultSimCamera();
  World w = emptyWorld();
  Box b;
  b.centre = {1.2, 0.15};
  b.sx_m = 0.2, b.sy_m = 0.3, b.sz_m = 0.3;
  w.boxes.push_back(b);
  Renderer r(w, cam);
  RenderOutput out;
  r.render({}, out);
  const Eigen::Vector3d front(1.1, 0.15, 0.15);  // centre of the face toward the robot
  const Px p = pixelOf(cam, front);
  EXPECT_EQ(out.label(p.v, p.u), 255);
  EXPECT_EQ(out.objectId(p.v, p.u), 1);
  EXPECT_NEAR(out.depth_m(p.v, p.u), zDepth(cam, front), 0.01);
  // Just beside the box (0.1 m to its right at floor level) is floor.
  const Px q = pixelOf(cam, {1.1, -0.1, 0.0});
  EXPECT_EQ(out.label(q.v, q.u), 0);
}

TEST(Renderer, robotPose_movesTheView_consistentlyWithTheWorldTransform) {
  const CameraModel cam = defaultSimCamera();
  World w = emptyWorld();
  const Pose2D pose{2.0, 1.0, M_PI / 2};  // facing +y
  // A box 1.2 m ahead and 0.1 m to the left of the robot: world (1.9, 2.2).
  Box b;
  b.centre = {2.0 - 0.1, 1.0 + 1.2};
  b.sx_m = 0.3, b.sy_m = 0.2, b.sz_m = 0.3;
  w.boxes.push_back(b);
  Renderer r(w, cam);
  RenderOutput out;
  r.render(pose, out);
  const Eigen::Vector3d front(1.1, 0.1, 0.15);  // robot frame
  const Px p = pixelOf(cam, front);
  EXPECT_EQ(out.objectId(p.v, p.u), 1);
  EXPECT_NEAR(out.depth_m(p.v, p.u), zDepth(cam, front), 0.01);
}

TEST(Renderer, lowBox_topFaceSeenFromAbove_hasTheTopsDepth) {
  const CameraModel cam = defaultSimCamera();
  World w = emptyWorld();
  Box b;
  b.centre = {0.8, 0.0};
  b.sx_m = 0.4, b.sy_m = 0.4, b.sz_m = 0.08;
  w.boxes.push_back(b);
  Renderer r(w, cam);
  RenderOutput out;
  r.render({}, out);
  const Eigen::Vector3d top(0.8, 0.0, 0.08);
  const Px p = pixelOf(cam, top);
  EXPECT_EQ(out.objectId(p.v, p.u), 1);
  EXPECT_NEAR(out.depth_m(p.v, p.u), zDepth(cam, top), 0.01);
}

TEST(Renderer, objectIds_followWorldOrder_wallsBoxesCylindersBalls) {
  const CameraModel cam = defaultSimCamera();
  World w = emptyWorld();
  w.walls.push_back({{1.5, 0.6}, {1.5, 0.35}, 0.4, {}});
  Box b;
  b.centre = {1.2, 0.12};
  b.sx_m = b.sy_m = b.sz_m = 0.12;
  w.boxes.push_back(b);
  w.cylinders.push_back({{1.2, -0.15}, 0.05, 0.3, {}});
  w.balls.push_back({{1.0, -0.4}, 0.06, {}});
  Renderer r(w, cam);
  RenderOutput out;
  r.render({}, out);
  const Px wall = pixelOf(cam, {1.5, 0.47, 0.2});
  const Px box = pixelOf(cam, {1.14, 0.12, 0.06});
  const Px cylinder = pixelOf(cam, {1.15, -0.15, 0.15});
  const Px ball = pixelOf(cam, {0.94, -0.4, 0.06});
  EXPECT_EQ(out.objectId(wall.v, wall.u), 1);
  EXPECT_EQ(out.objectId(box.v, box.u), 2);
  EXPECT_EQ(out.objectId(cylinder.v, cylinder.u), 3);
  EXPECT_EQ(out.objectId(ball.v, ball.u), 4);
  EXPECT_NEAR(out.depth_m(cylinder.v, cylinder.u), zDepth(cam, {1.15, -0.15, 0.15}), 0.01);
  EXPECT_NEAR(out.depth_m(ball.v, ball.u), zDepth(cam, {0.94, -0.4, 0.06}), 0.01);
  for (const Px& p : {wall, box, cylinder, ball}) EXPECT_EQ(out.label(p.v, p.u), 255);
}

TEST(Renderer, sensorNoise_isDeterministicPerSeed_andAbsentWithZeroSigma) {
  const CameraModel cam = defaultSimCamera();
  World w = emptyWorld();
  w.noiseSigma = 3.0;
  Renderer r(w, cam);
  RenderOutput a, b, c;
  r.render({}, a, 7);
  r.render({}, b, 7);
  r.render({}, c, 8);
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.image, c.image, cv::NORM_INF), 0.0);
  // The noise has about the requested standard deviation (difference of two
  // independent samples: sigma * sqrt(2)).
  cv::Mat diff;
  cv::subtract(cv::Mat(a.image), cv::Mat(c.image), diff, cv::noArray(), CV_32FC3);
  cv::Scalar mean, sd;
  cv::meanStdDev(diff.reshape(1), mean, sd);
  EXPECT_NEAR(sd[0], 3.0 * std::sqrt(2.0), 0.6);

  w.noiseSigma = 0;
  Renderer quiet(w, cam);
  quiet.render({}, a, 1);
  quiet.render({}, b, 2);
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);
}

TEST(Renderer, distortion_changesTheImageNearTheEdges_notAtTheCentre) {
  CameraModel straight = defaultSimCamera();
  straight.dist = {0, 0, 0, 0, 0};
  CameraModel distorted = straight;
  distorted.dist = {-0.05, 0, 0, 0, 0};
  Renderer a(emptyWorld(), straight), b(emptyWorld(), distorted);
  RenderOutput oa, ob;
  a.render({}, oa);
  b.render({}, ob);
  const int cu = static_cast<int>(straight.cx), cv_ = static_cast<int>(straight.cy);
  EXPECT_NEAR(oa.depth_m(cv_, cu), ob.depth_m(cv_, cu), 1e-3 * oa.depth_m(cv_, cu));
  const int eu = 3, ev = straight.height - 3;
  EXPECT_GT(std::abs(oa.depth_m(ev, eu) - ob.depth_m(ev, eu)), 0.01 * oa.depth_m(ev, eu));
}

TEST(Renderer, castShadow_darkensTheFloorBehindAnObstacle) {
  const CameraModel cam = defaultSimCamera();
  World w = emptyWorld();
  Box b;
  b.centre = {1.2, 0.45};
  b.sx_m = b.sy_m = 0.15;
  b.sz_m = 0.6;
  w.boxes.push_back(b);
  w.light.direction = {0.0, -1.0, -1.0};  // travels to the right: the shadow falls toward -y
  w.light.softness_m = 0.01;
  Renderer lit(w, cam);
  w.light.shadows = false;
  Renderer unshadowed(w, cam);
  RenderOutput a, c;
  lit.render({}, a);
  unshadowed.render({}, c);
  const Px inShadow = pixelOf(cam, {1.2, 0.0, 0.0});  // 0.45 m from the box, shadow is 0.6 m long
  const Px open = pixelOf(cam, {0.7, -0.3, 0.0});
  ASSERT_EQ(a.label(inShadow.v, inShadow.u), 0);
  const double shadowed = cv::sum(a.image(inShadow.v, inShadow.u))[0];
  const double plain = cv::sum(c.image(inShadow.v, inShadow.u))[0];
  EXPECT_LT(shadowed, 0.8 * plain);
  EXPECT_NEAR(cv::sum(a.image(open.v, open.u))[0], cv::sum(c.image(open.v, open.u))[0], 4.0);
}

TEST(Renderer, everyTexture_rendersWithoutFlatImages) {
  for (FloorTexture t : {FloorTexture::Plain, FloorTexture::Tiles, FloorTexture::Carpet, FloorTexture::Checker,
                         FloorTexture::Pattern}) {
    World w = emptyWorld();
    w.floor.texture = t;
    w.floor.scale_m = t == FloorTexture::Carpet ? 0.08 : 0.3;
    CameraModel small = defaultSimCamera();  // a quarter of the pixels keeps the test quick
    small.width = 320, small.height = 240, small.fx /= 2, small.fy /= 2, small.cx = 159.5, small.cy = 119.5;
    Renderer r(w, small);
    RenderOutput out;
    r.render({0.1, 0.2, 0.3}, out);
    cv::Scalar mean, sd;
    cv::meanStdDev(out.image(cv::Rect(0, 120, 320, 120)), mean, sd);
    EXPECT_GT(mean[0], 40) << floorTextureName(t);
    EXPECT_LT(mean[0], 230) << floorTextureName(t);
    EXPECT_GT(sd[0], 0.5) << floorTextureName(t);  // not flat
  }
}

// The image-only path (used by the closed loop) must give the very pixels of
// the full render: with objects, shadows, a textured floor, sensor noise and
// moving obstacles away from their starting poses.
TEST(Renderer, renderImage_isBitIdenticalToRenderImage) {
  for (const char* name : {"corridor", "office", "shadows", "carpet", "walker"}) {
    const auto s = builtinScenario(name);
    ASSERT_TRUE(s.has_value()) << name;
    Renderer r(s->world, s->camera);
    std::vector<MoverPose> movers = MovingObstacles(s->world).poses();
    for (auto& p : movers) p.centre.x() += 0.3, p.heading_rad += 0.4;
    RenderOutput full;
    r.render(s->start, full, 7, movers);
    cv::Mat3b image;
    r.renderImage(s->start, image, 7, movers);
    ASSERT_EQ(image.size(), full.image.size()) << name;
    EXPECT_EQ(cv::norm(image, full.image, cv::NORM_INF), 0.0) << name;
    // A different seed changes the noise, so the comparison above can fail.
    r.renderImage(s->start, image, 8, movers);
    if (s->world.noiseSigma > 0) {
      EXPECT_GT(cv::norm(image, full.image, cv::NORM_INF), 0.0) << name;
    }
  }
}
