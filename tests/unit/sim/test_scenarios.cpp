#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "free_space.hpp"

#include "sightline/sim/movers.hpp"
#include "sightline/sim/renderer.hpp"
#include "sightline/sim/sim_robot.hpp"
#include "sightline/sim/world.hpp"

using namespace sightline;
using namespace sightline::sim;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string refused(const std::string& text) {
  std::string err;
  const auto s = parseScenarioJson(text, err);
  EXPECT_FALSE(s.has_value()) << text;
  return err;
}

}  // namespace

TEST(Scenarios, everyBuiltin_loadsByName_andStartsCollisionFree) {
  const auto names = builtinScenarioNames();
  for (const char* required : {"corridor", "office", "arena", "shadows", "camouflage", "carpet", "table-legs", "cable",
                               "wall-close", "dim", "ranging"})
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  for (const auto& n : names) {
    std::string err;
    const auto s = loadScenario(n, err);
    ASSERT_TRUE(s.has_value()) << n << ": " << err;
    EXPECT_EQ(s->name, n);
    EXPECT_FALSE(s->description.empty()) << n;
    EXPECT_FALSE(discCollides(s->world, s->start.x_m, s->start.y_m, s->robot.radius_m)) << n;
    EXPECT_EQ(s->camera.width, 640);
    EXPECT_EQ(s->camera.height, 480);
  }
}

TEST(Scenarios, perceptionSet_isUnchanged_andTheClosedLoopSetFollowsIt) {
  // The evaluation report iterates over the perception set; its figures depend on it.
  const std::vector<std::string> perception{"corridor", "office", "arena", "shadows", "camouflage", "carpet",
                                            "table-legs", "cable", "wall-close", "dim", "ranging"};
  EXPECT_EQ(perceptionScenarioNames(), perception);
  const auto closed = closedLoopScenarioNames();
  EXPECT_GE(closed.size(), 8u);
  std::vector<std::string> all = perception;
  all.insert(all.end(), closed.begin(), closed.end());
  EXPECT_EQ(builtinScenarioNames(), all);
  EXPECT_EQ(builtinScenarioNames().front(), "corridor");  // the GUI's default
}

TEST(Scenarios, everyResourceFile_isABuiltin_andLoadsToTheSameScenario) {
  const std::filesystem::path dir = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "resources/scenarios/builtin";
  std::vector<std::string> stems;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    const std::string stem = e.path().stem().string();
    stems.push_back(stem);
    std::string err;
    const auto fromFile = loadScenario(e.path().string(), err);
    ASSERT_TRUE(fromFile) << err;
    EXPECT_EQ(fromFile->name, stem);
    const auto names = builtinScenarioNames();
    ASSERT_NE(std::find(names.begin(), names.end(), stem), names.end()) << stem << " is not listed";
    if (stem == "ranging") continue;  // the generator adds the balls
    EXPECT_EQ(scenarioToJson(*fromFile), scenarioToJson(*builtinScenario(stem))) << stem;
  }
  EXPECT_EQ(stems.size(), builtinScenarioNames().size());
}

TEST(Scenarios, closedLoopBuiltins_haveAFreeStart_roomToDrive_andClutter) {
  for (const auto& n : closedLoopScenarioNames()) {
    SCOPED_TRACE(n);
    const Scenario s = *builtinScenario(n);
    EXPECT_FALSE(discCollides(s.world, s.start.x_m, s.start.y_m, s.robot.radius_m + 0.15));
    Eigen::Vector2d lo, hi;
    test::wallBounds(s, lo, hi);
    EXPECT_GT(test::reachableArea(s, lo, hi), 10.0);  // square metres the robot can reach
    EXPECT_GE(s.world.boxes.size() + s.world.cylinders.size() + s.world.balls.size() + s.world.movers.size(), 3u);
    const double near = (s.world.movers.empty() ? 1e9 : MovingObstacles(s.world).distance({s.start.x_m, s.start.y_m}));
    EXPECT_GT(near, s.robot.radius_m + 0.3);
  }
  EXPECT_FALSE(builtinScenario("ball-crossing")->world.movers.empty());
  EXPECT_EQ(builtinScenario("walker")->world.movers.at(0).shape, MoverShape::Person);
  EXPECT_LT(builtinScenario("dim-clutter")->world.light.brightness, 0.5);
}

TEST(Scenarios, roomsAndLegs_expandToWallsAndCylinders_commentsAreAllowed) {
  std::string err;
  const auto s = parseScenarioJson(R"({"comment": "x",
      "rooms": [{"min": [-1, -2], "max": [3, 2], "height_m": 0.7, "comment": "outer"}],
      "walls": [{"a": [1, -2], "b": [1, -1]}],
      "legs": [{"centre": [2, 1], "sx_m": 0.4, "sy_m": 0.2, "radius_m": 0.01, "height_m": 0.45}],
      "cylinders": [{"centre": [2, -1]}]})", err);
  ASSERT_TRUE(s) << err;
  ASSERT_EQ(s->world.walls.size(), 5u);
  EXPECT_EQ(s->world.walls[0].a, Eigen::Vector2d(-1, -2));
  EXPECT_EQ(s->world.walls[0].b, Eigen::Vector2d(3, -2));
  EXPECT_EQ(s->world.walls[3].b, Eigen::Vector2d(-1, -2));
  EXPECT_DOUBLE_EQ(s->world.walls[2].height_m, 0.7);
  EXPECT_EQ(s->world.walls[4].a, Eigen::Vector2d(1, -2));
  ASSERT_EQ(s->world.cylinders.size(), 5u);
  EXPECT_EQ(s->world.cylinders[0].centre, Eigen::Vector2d(1.8, 0.9));
  EXPECT_EQ(s->world.cylinders[3].centre, Eigen::Vector2d(2.2, 1.1));
  EXPECT_DOUBLE_EQ(s->world.cylinders[3].radius_m, 0.01);
  EXPECT_EQ(s->world.cylinders[4].centre, Eigen::Vector2d(2, -1));
}

TEST(Scenarios, movers_roundTripThroughJson_andBadMoversAreRefusedByName) {
  std::string err;
  const auto s = parseScenarioJson(R"({"movers": [
      {"shape": "ball", "radius_m": 0.1, "position": [2, 0], "velocity_mps": [0.1, 0.4]},
      {"shape": "person", "path": [[3, -1], [3, 1]], "speed_mps": 0.7, "yield_m": 0.3},
      {"shape": "box", "sx_m": 0.5, "sy_m": 0.3, "path": [[5, 0], [6, 0], [6, 1]], "loop": true}]})", err);
  ASSERT_TRUE(s) << err;
  ASSERT_EQ(s->world.movers.size(), 3u);
  EXPECT_EQ(s->world.movers[0].motion, MoverMotion::Bounce);
  EXPECT_EQ(s->world.movers[1].motion, MoverMotion::Path);
  EXPECT_EQ(s->world.movers[1].position, Eigen::Vector2d(3, -1));
  EXPECT_DOUBLE_EQ(s->world.movers[1].radius_m, 0.06);  // a person's leg by default
  EXPECT_TRUE(s->world.movers[2].loop);
  const std::string text = scenarioToJson(*s);
  const auto back = parseScenarioJson(text, err);
  ASSERT_TRUE(back) << err;
  EXPECT_EQ(scenarioToJson(*back), text);

  EXPECT_TRUE(contains(refused(R"({"movers":[{"shape":"dog","position":[2,0],"velocity_mps":[0,0]}]})"),
                       "movers[0].shape must be one of"));
  EXPECT_TRUE(contains(refused(R"({"movers":[{"position":[2,0]}]})"), "movers[0].velocity_mps is missing"));
  EXPECT_TRUE(contains(refused(R"({"movers":[{"path":[[2,0]]}]})"), "movers[0].path must be an array of at least 2"));
  EXPECT_TRUE(contains(refused(R"({"movers":[{"path":[[2,0],[3,0]],"position":[2,0]}]})"), "replaces position"));
  EXPECT_TRUE(contains(refused(R"({"movers":[{"position":[0.1,0],"velocity_mps":[1,0]}]})"),
                       "movers[0] starts on the robot"));
  EXPECT_TRUE(contains(refused(R"({"walls":[{"a":[3,-1],"b":[3,1]}],
                                   "movers":[{"shape":"person","path":[[2,0],[4,0]]}]})"),
                       "movers[0].path runs through an obstacle"));
  EXPECT_TRUE(contains(refused(R"({"movers":[{"position":[2,0],"velocity_mps":[1,0],"speed":1}]})"),
                       "unknown field movers[0].speed"));
}

TEST(Scenarios, defaultCamera_seesTheFloorFromUnder30cmToSeveralMetres) {
  const CameraModel cam = defaultSimCamera();
  auto floorRange = [&](double u, double v) {
    const Eigen::Vector3d r = cam.rayInRobot({u, v});
    const Eigen::Vector3d c = cam.positionInRobot();
    const double t = c.z() / -r.z();
    return std::hypot(c.x() + t * r.x(), c.y() + t * r.y());
  };
  EXPECT_LT(floorRange(cam.cx, cam.height - 1), 0.3);
  EXPECT_GT(floorRange(cam.cx, 60), 3.0);
  EXPECT_GT(cam.rayInRobot({cam.cx, 0}).z(), 0);  // the horizon is in view
}

TEST(Scenarios, unknownName_orMissingFile_isRefusedWithAMessage) {
  std::string err;
  EXPECT_FALSE(loadScenario("no-such-scenario", err).has_value());
  EXPECT_TRUE(contains(err, "no-such-scenario")) << err;
  EXPECT_TRUE(contains(err, "corridor")) << err;  // lists the built-ins
}

TEST(Scenarios, jsonRoundTrip_ofEveryBuiltin_preservesTheScenario) {
  for (const auto& n : builtinScenarioNames()) {
    const Scenario s = *builtinScenario(n);
    const std::string text = scenarioToJson(s);
    std::string err;
    const auto back = parseScenarioJson(text, err);
    ASSERT_TRUE(back.has_value()) << n << ": " << err;
    EXPECT_EQ(scenarioToJson(*back), text) << n;
    EXPECT_EQ(back->name, s.name);
    EXPECT_EQ(back->camera, s.camera) << n;
    ASSERT_EQ(back->world.boxes.size(), s.world.boxes.size());
    for (size_t i = 0; i < s.world.boxes.size(); ++i) {
      EXPECT_NEAR(back->world.boxes[i].yaw_rad, s.world.boxes[i].yaw_rad, 1e-12);
      EXPECT_NEAR(back->world.boxes[i].colour[0], s.world.boxes[i].colour[0], 1e-4);  // BGR kept through RGB
      EXPECT_NEAR(back->world.boxes[i].colour[2], s.world.boxes[i].colour[2], 1e-4);
    }
    EXPECT_EQ(back->world.walls.size(), s.world.walls.size());
    EXPECT_EQ(back->world.cylinders.size(), s.world.cylinders.size());
    EXPECT_EQ(back->world.balls.size(), s.world.balls.size());
    ASSERT_EQ(back->world.movers.size(), s.world.movers.size());
    for (size_t i = 0; i < s.world.movers.size(); ++i) {
      EXPECT_EQ(back->world.movers[i].shape, s.world.movers[i].shape);
      EXPECT_EQ(back->world.movers[i].path, s.world.movers[i].path);
      EXPECT_EQ(back->world.movers[i].velocity_mps, s.world.movers[i].velocity_mps);
    }
    EXPECT_EQ(back->world.floor.texture, s.world.floor.texture);
    EXPECT_DOUBLE_EQ(back->world.light.brightness, s.world.light.brightness);
    EXPECT_NEAR(back->start.theta_rad, s.start.theta_rad, 1e-12);
  }
}

TEST(Scenarios, jsonColours_areRgb_convertedToBgr) {
  std::string err;
  const auto s = parseScenarioJson(R"({"boxes":[{"centre":[1,0],"colour":[1.0,0.5,0.0]}]})", err);
  ASSERT_TRUE(s.has_value()) << err;
  EXPECT_FLOAT_EQ(s->world.boxes[0].colour[0], 0.0f);  // blue
  EXPECT_FLOAT_EQ(s->world.boxes[0].colour[1], 0.5f);
  EXPECT_FLOAT_EQ(s->world.boxes[0].colour[2], 1.0f);  // red
}

TEST(Scenarios, badJson_isRefused_withTheFieldNamed) {
  EXPECT_TRUE(contains(refused("{ not json"), "not valid JSON"));
  EXPECT_TRUE(contains(refused("[1,2]"), "scenario must be an object"));
  const std::string boxes = R"({"boxes":[{"centre":[1,0]},{"centre":[2,0]},{"centre":[3,0],"sx_m":-0.2}]})";
  EXPECT_TRUE(contains(refused(boxes), "boxes[2].sx_m must be positive")) << refused(boxes);
  EXPECT_TRUE(contains(refused(R"({"boxes":[{"sx_m":0.2}]})"), "boxes[0].centre is missing"));
  EXPECT_TRUE(contains(refused(R"({"walls":[{"a":[0,0],"b":[1,"x"]}]})"), "walls[0].b[1] must be a number"));
  EXPECT_TRUE(contains(refused(R"({"cylinders":[{"centre":[1,0],"colour":[1,2,0]}]})"),
                       "cylinders[0].colour must be [r, g, b] with values in 0..1"));
  EXPECT_TRUE(contains(refused(R"({"floor":{"texture":"marble"}})"), "floor.texture must be one of"));
  EXPECT_TRUE(contains(refused(R"({"balls":[{"centre":[1,0],"radius":0.1}]})"), "unknown field balls[0].radius"));
  EXPECT_TRUE(contains(refused(R"({"light":{"direction":[0,0,1]}})"), "light.direction"));
  EXPECT_TRUE(contains(refused(R"({"camera":{"width":0}})"), "camera.width must be an integer"));
  EXPECT_TRUE(contains(refused(R"({"camera":{"mount":{"pitch_deg":120}}})"), "camera.mount.pitch_deg must be in"));
  EXPECT_TRUE(contains(refused(R"({"robot":{"max_v_mps":0}})"), "robot.max_v_mps must be positive"));
  EXPECT_TRUE(contains(refused(R"({"cylinders":[{"centre":[0.05,0]}]})"), "start"));  // robot starts inside it
}

TEST(Scenarios, sampleFiles_inResources_load_andRender) {
  for (const char* f : {"hallway_junction.json", "playroom.json"}) {
    const std::string path = std::string(SIGHTLINE_SOURCE_DIR) + "/resources/scenarios/" + f;
    std::string err;
    const auto s = loadScenario(path, err);
    ASSERT_TRUE(s.has_value()) << path << ": " << err;
    EXPECT_FALSE(s->world.walls.empty());
    Renderer r(s->world, s->camera);
    RenderOutput out;
    r.render(s->start, out);
    EXPECT_GT(cv::countNonZero(out.label == 0), s->camera.width * s->camera.height / 4) << f;  // floor in view
  }
}

TEST(Scenarios, sampleFile_cameraFields_overrideTheDefaultCamera) {
  std::string err;
  const auto s = loadScenario(std::string(SIGHTLINE_SOURCE_DIR) + "/resources/scenarios/playroom.json", err);
  ASSERT_TRUE(s.has_value()) << err;
  EXPECT_NEAR(s->camera.fx, 320.0 / std::tan(45 * M_PI / 180), 1e-9);
  EXPECT_DOUBLE_EQ(s->camera.mount.height_m, 0.12);
  EXPECT_DOUBLE_EQ(s->camera.mount.yaw_deg, 0.0);
  EXPECT_DOUBLE_EQ(s->robot.radius_m, 0.1);
}

TEST(Scenarios, ranging_placesFiveBallsAtTheDistanceAndBearings_allInView) {
  for (double d : {0.10, 0.30, 0.50}) {
    const Scenario s = rangingScenario(d);
    ASSERT_EQ(s.world.balls.size(), 5u);
    EXPECT_FALSE(discCollides(s.world, s.start.x_m, s.start.y_m, s.robot.radius_m)) << d;
    const Eigen::Vector3d cam = s.camera.positionInRobot();
    const double bearings[] = {-60, -30, 0, 30, 60};
    for (size_t i = 0; i < 5; ++i) {
      const Ball& b = s.world.balls[i];
      const Eigen::Vector2d rel = b.centre - cam.head<2>();
      EXPECT_NEAR(rel.norm(), d, 1e-9);
      EXPECT_NEAR(std::atan2(rel.y(), rel.x()) * 180 / M_PI, bearings[i], 1e-9);
      // The ball's floor contact is in the image.
      const auto px = s.camera.projectRobot({b.centre.x() - b.radius_m, b.centre.y(), 0.0});
      ASSERT_TRUE(px.has_value());
      EXPECT_GT(px->x(), 0);
      EXPECT_LT(px->x(), s.camera.width - 1);
      EXPECT_LT(px->y(), s.camera.height - 1) << d;
    }
  }
  std::string err;
  const auto s = loadScenario("ranging:0.25", err);
  ASSERT_TRUE(s.has_value()) << err;
  EXPECT_NEAR((s->world.balls[2].centre - s->camera.positionInRobot().head<2>()).norm(), 0.25, 1e-9);
  EXPECT_FALSE(loadScenario("ranging:abc", err).has_value());
  EXPECT_TRUE(contains(err, "ranging:<distance_m>")) << err;
}

TEST(Scenarios, rangingWideCamera_raysRoundTripThroughProjection_evenInTheCorners) {
  // The ranging camera is very wide (130 deg); the renderer's rays come from the
  // iterative undistortion, so check that it still inverts the projection.
  const CameraModel cam = rangingScenario(0.3).camera;
  for (const auto& px : {Eigen::Vector2d(2, cam.height - 3), Eigen::Vector2d(cam.width - 3, cam.height - 3),
                         Eigen::Vector2d(cam.cx, cam.height - 1), Eigen::Vector2d(40, cam.cy + 60)}) {
    const Eigen::Vector3d r = cam.rayInRobot(px);
    ASSERT_LT(r.z(), 0);
    const Eigen::Vector3d floor = cam.positionInRobot() + r * (cam.mount.height_m / -r.z());
    const auto back = cam.projectRobot(floor);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR(back->x(), px.x(), 0.5);
    EXPECT_NEAR(back->y(), px.y(), 0.5);
  }
}
