// Moving obstacles: motion, collisions with the robot, rendering, determinism.
#include <gtest/gtest.h>

#include <cmath>

#include "sightline/sim/movers.hpp"
#include "sightline/sim/renderer.hpp"
#include "sightline/sim/sim_robot.hpp"
#include "sightline/sim/simulation.hpp"

using namespace sightline;
using namespace sightline::sim;

namespace {

World room(double x0, double y0, double x1, double y1) {
  World w;
  w.walls.push_back({{x0, y0}, {x1, y0}, 0.5, {}});
  w.walls.push_back({{x1, y0}, {x1, y1}, 0.5, {}});
  w.walls.push_back({{x1, y1}, {x0, y1}, 0.5, {}});
  w.walls.push_back({{x0, y1}, {x0, y0}, 0.5, {}});
  return w;
}

Mover ball(Eigen::Vector2d p, Eigen::Vector2d v, double r = 0.1) {
  Mover m;
  m.shape = MoverShape::Ball;
  m.motion = MoverMotion::Bounce;
  m.radius_m = r;
  m.position = p;
  m.velocity_mps = v;
  return m;
}

Mover walker(std::vector<Eigen::Vector2d> path, double speed, bool loop = false) {
  Mover m;
  m.shape = MoverShape::Person;
  m.motion = MoverMotion::Path;
  m.radius_m = 0.06;
  m.height_m = 0.85;
  m.path = std::move(path);
  m.position = m.path.front();
  m.speed_mps = speed;
  m.loop = loop;
  return m;
}

const Eigen::Vector2d kFar(100, 100);  // a robot out of the way

}  // namespace

TEST(Movers, bouncingBall_movesStraight_thenReflectsOffAWall_andStaysInside) {
  World w = room(-2, -2, 2, 2);
  w.movers.push_back(ball({0, 0}, {0.5, 0.0}));
  MovingObstacles mv(w);
  for (int i = 0; i < 100; ++i) mv.step(0.01, kFar, 0.12);  // 1 s
  EXPECT_NEAR(mv.poses()[0].centre.x(), 0.5, 1e-9);
  EXPECT_NEAR(mv.poses()[0].centre.y(), 0.0, 1e-12);
  EXPECT_NEAR(mv.poses()[0].heading_rad, 0.0, 1e-12);
  double maxX = 0;
  for (int i = 0; i < 600; ++i) {  // 6 s more: reaches x = 1.9 at t = 3.8 s and comes back
    mv.step(0.01, kFar, 0.12);
    maxX = std::max(maxX, mv.poses()[0].centre.x());
    ASSERT_GE(staticObstacleDistance(w, mv.poses()[0].centre), 0.1 - 1e-9);
  }
  EXPECT_GT(maxX, 1.89);
  EXPECT_LT(maxX, 1.9 + 1e-9);
  EXPECT_NEAR(mv.poses()[0].centre.x(), 0.3, 0.02);  // on its way back: 1.9 - 0.5 * (7 - 3.8)
  EXPECT_NEAR(std::abs(mv.poses()[0].heading_rad), M_PI, 1e-9);
}

TEST(Movers, bouncingBall_offABox_keepsItsSpeed_andNeverEntersIt) {
  World w = room(-3, -3, 3, 3);
  w.boxes.push_back({{1.0, 0.3}, 0.4, 0.4, 0.3, 0.4, {}});
  w.movers.push_back(ball({-1, 0}, {0.6, 0.1}));
  MovingObstacles mv(w);
  for (int i = 0; i < 3000; ++i) {
    mv.step(0.01, kFar, 0.12);
    ASSERT_GE(staticObstacleDistance(w, mv.poses()[0].centre), 0.1 - 1e-9) << i;
  }
  // Reflections keep the speed: one step's travel is v dt (or 0 on a bounce step).
  const Eigen::Vector2d before = mv.poses()[0].centre;
  mv.step(0.01, kFar, 0.12);
  const double travelled = (mv.poses()[0].centre - before).norm();
  EXPECT_TRUE(std::abs(travelled - 0.01 * std::hypot(0.6, 0.1)) < 1e-9 || travelled == 0.0);
}

TEST(Movers, pathWalker_walksBackAndForth_atItsSpeed_facingItsWay) {
  World w = room(-3, -3, 3, 3);
  w.movers.push_back(walker({{0, -2}, {0, 2}}, 0.5));
  MovingObstacles mv(w);
  EXPECT_NEAR(mv.poses()[0].heading_rad, M_PI / 2, 1e-12);
  for (int i = 0; i < 400; ++i) mv.step(0.01, kFar, 0.12);  // 4 s: 2 m
  EXPECT_NEAR(mv.poses()[0].centre.y(), 0.0, 1e-6);
  for (int i = 0; i < 500; ++i) mv.step(0.01, kFar, 0.12);  // 5 s more: to y = 2 and 0.5 m back
  EXPECT_NEAR(mv.poses()[0].centre.y(), 1.5, 1e-6);
  EXPECT_NEAR(mv.poses()[0].centre.x(), 0.0, 1e-12);
  EXPECT_NEAR(mv.poses()[0].heading_rad, -M_PI / 2, 1e-12);
  // Two legs, either side of the path, swinging.
  const auto legs = moverParts(w.movers[0], mv.poses()[0]);
  ASSERT_EQ(legs.size(), 2u);
  EXPECT_NEAR(std::abs(legs[0].centre.x() - legs[1].centre.x()), w.movers[0].legSpacing_m, 1e-9);
}

TEST(Movers, loopPath_returnsToItsStart_afterOnePerimeter) {
  World w = room(-3, -3, 3, 3);
  Mover m = walker({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, 0.4, true);
  m.shape = MoverShape::Box;
  w.movers.push_back(m);
  MovingObstacles mv(w);
  for (int i = 0; i < 500; ++i) mv.step(0.02, kFar, 0.12);  // 10 s: 4 m = the perimeter
  EXPECT_NEAR(mv.poses()[0].centre.x(), 0.0, 1e-6);
  EXPECT_NEAR(mv.poses()[0].centre.y(), 0.0, 1e-6);
  for (int i = 0; i < 75; ++i) mv.step(0.02, kFar, 0.12);  // 0.6 m on: along the first side
  EXPECT_NEAR(mv.poses()[0].centre.x(), 0.6, 1e-6);
  EXPECT_NEAR(mv.poses()[0].heading_rad, 0.0, 1e-12);
}

TEST(Movers, walker_waitsForAParkedRobot_thenWalksOnWhenItLeaves) {
  World w = room(-3, -3, 3, 3);
  w.movers.push_back(walker({{0, -2}, {0, 2}}, 0.6));
  MovingObstacles mv(w);
  const Eigen::Vector2d robot(0.0, 0.5);
  for (int i = 0; i < 1000; ++i) {
    mv.step(0.01, robot, 0.12);
    ASSERT_FALSE(mv.discCollides(robot, 0.12)) << i;
  }
  const double waitedAt = mv.poses()[0].centre.y();
  EXPECT_LT(waitedAt, 0.5);
  EXPECT_GT(mv.distance(robot) - 0.12, w.movers[0].yield_m - 0.02);
  for (int i = 0; i < 100; ++i) mv.step(0.01, kFar, 0.12);
  EXPECT_GT(mv.poses()[0].centre.y(), waitedAt + 0.5);
}

TEST(Movers, robotDrivingIntoAWalker_isBlocked_andCountsACollision) {
  World w = room(-3, -3, 3, 3);
  Mover post = walker({{1.0, -0.02}, {1.0, 0.02}}, 0.01);  // a slowly pacing post
  post.shape = MoverShape::Cylinder;
  post.radius_m = 0.15;
  post.yield_m = 0;  // stands its ground
  w.movers.push_back(post);
  RobotSpec spec;
  SimRobot r(w, spec, {});
  r.setCommand({0.4, 0});
  for (int i = 0; i < 300; ++i) r.step(0.02);
  EXPECT_EQ(r.collisions(), 1);
  EXPECT_TRUE(r.inContact());
  EXPECT_TRUE(r.bumpState().front && r.bumpState().stalled);
  EXPECT_NEAR(r.truePose().x_m, 1.0 - 0.15 - 0.12, 0.01);
  EXPECT_FALSE(r.movers().discCollides({r.truePose().x_m, r.truePose().y_m}, spec.radius_m));
}

TEST(Movers, ballRollingIntoAParkedRobot_bouncesOff_andCountsACollision) {
  World w = room(-3, -3, 3, 3);
  w.movers.push_back(ball({1.5, 0}, {-0.5, 0}));
  SimRobot r(w, RobotSpec{}, {});
  bool struck = false;
  for (int i = 0; i < 400; ++i) {
    r.step(0.01);
    struck = struck || r.bumpState().front;
  }
  EXPECT_EQ(r.collisions(), 1);
  EXPECT_TRUE(struck);
  EXPECT_GT(r.movers().poses()[0].centre.x(), 0.5);  // on its way back
  EXPECT_NEAR(r.truePose().x_m, 0.0, 1e-12);         // the robot is not pushed
}

TEST(Movers, motion_isDeterministic_forTheSameCommands) {
  std::string err;
  const auto sc = loadScenario("walker", err);
  ASSERT_TRUE(sc) << err;
  auto run = [&] {
    SimRobot r(sc->world, sc->robot, sc->start, 3);
    for (int i = 0; i < 500; ++i) {
      r.setCommand({0.3, 0.4 * std::sin(0.01 * i)});
      r.step(0.02);
    }
    return std::make_pair(r.truePose(), r.movers().poses());
  };
  const auto a = run(), b = run();
  EXPECT_EQ(a.first, b.first);
  ASSERT_EQ(a.second.size(), b.second.size());
  for (size_t i = 0; i < a.second.size(); ++i) {
    EXPECT_EQ(a.second[i].centre, b.second[i].centre);
    EXPECT_EQ(a.second[i].heading_rad, b.second[i].heading_rad);
  }
}

TEST(Movers, rendered_withGroundTruth_atTheirCurrentPose) {
  World w = room(-3, -3, 5, 3);
  w.movers.push_back(ball({1.5, 0.0}, {0.0, 0.5}, 0.12));
  const CameraModel cam = defaultSimCamera();
  Renderer rd(w, cam);
  MovingObstacles mv(w);
  const auto idAt = [&](const RenderOutput& o, const Eigen::Vector3d& pRobot) {
    const auto px = cam.projectRobot(pRobot);
    EXPECT_TRUE(px.has_value());
    return o.objectId(static_cast<int>(px->y()), static_cast<int>(px->x()));
  };
  RenderOutput out;
  rd.render({}, out, 1, mv.poses());
  const std::uint16_t moverId = 5;  // after the four walls
  EXPECT_EQ(idAt(out, {1.5 - 0.11, 0.0, 0.12}), moverId);
  EXPECT_EQ(out.label(static_cast<int>(cam.projectRobot({1.39, 0.0, 0.12})->y()),
                      static_cast<int>(cam.projectRobot({1.39, 0.0, 0.12})->x())),
            255);
  for (int i = 0; i < 100; ++i) mv.step(0.01, kFar, 0.12);  // 0.5 m to the left
  rd.render({}, out, 1, mv.poses());
  EXPECT_NE(idAt(out, {1.5 - 0.11, 0.0, 0.12}), moverId);
  EXPECT_EQ(idAt(out, {1.5 - 0.11, 0.5, 0.12}), moverId);
}

TEST(Movers, castShadow_darkensTheFloorNextToAMover) {
  World w = room(-3, -3, 5, 3);
  w.noiseSigma = 0;
  w.light.direction = {0.0, 1.0, -1.0};  // shadows fall to +y
  Mover m = ball({1.5, 0.0}, {0.0, 0.0}, 0.05);
  m.shape = MoverShape::Cylinder;
  m.height_m = 0.6;
  w.movers.push_back(m);
  World unlit = w;
  unlit.light.shadows = false;
  const CameraModel cam = defaultSimCamera();
  RenderOutput a, b;
  Renderer(w, cam).render({}, a, 0);
  Renderer(unlit, cam).render({}, b, 0);
  const auto px = cam.projectRobot({1.5, 0.25, 0.0});
  ASSERT_TRUE(px.has_value());
  const cv::Vec3b inShadow = a.image(static_cast<int>(px->y()), static_cast<int>(px->x()));
  const cv::Vec3b plain = b.image(static_cast<int>(px->y()), static_cast<int>(px->x()));
  EXPECT_LT(inShadow[1] + 20, plain[1]);
}

TEST(Movers, simulation_rendersMoversWhereThePhysicsPutsThem) {
  std::string err;
  auto sc = loadScenario("ball-crossing", err);
  ASSERT_TRUE(sc) << err;
  Simulation sim(*sc, 1);
  const auto p0 = sim.moverPoses();
  for (int i = 0; i < 50; ++i) sim.step(0.02);
  const auto p1 = sim.moverPoses();
  ASSERT_EQ(p1.size(), 2u);
  EXPECT_GT((p1[0].centre - p0[0].centre).norm(), 0.3);
  RenderOutput gt;
  sim.renderFrame(&gt);
  RenderOutput direct;
  Renderer(sc->world, sc->camera).render(sim.truePose(), direct, 1 * 1000003ull + 0, p1);
  EXPECT_EQ(cv::norm(gt.objectId, direct.objectId, cv::NORM_INF), 0.0);
}
