#pragma once
// The simulated world: a textured floor, walls, boxes, cylinders and balls,
// moving obstacles, lit diffusely; a differential-drive robot; scenarios
// (built-in JSON resources, JSON files, or generated: ranging:D, random:SEED).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/common/types.hpp"
#include "sightline/geometry/camera_model.hpp"
#include "sightline/geometry/four_spot.hpp"
#include "sightline/sim/overhead_camera.hpp"

namespace sightline::sim {

// Pattern: a patterned carpet (diamond lattice and dots over carpet noise).
enum class FloorTexture { Plain, Tiles, Carpet, Checker, Pattern };

struct Floor {
  FloorTexture texture = FloorTexture::Tiles;
  cv::Vec3f colour{0.55f, 0.55f, 0.58f};   // BGR in [0,1]
  cv::Vec3f colour2{0.45f, 0.47f, 0.50f};  // second colour (grout, checker, carpet fleck)
  double scale_m = 0.30;                   // tile / checker / noise size
};

struct Wall {
  Eigen::Vector2d a, b;  // world floor points
  double height_m = 0.5;
  cv::Vec3f colour{0.8f, 0.8f, 0.75f};
};
struct Box {
  Eigen::Vector2d centre;
  double sx_m = 0.2, sy_m = 0.2, sz_m = 0.2;
  double yaw_rad = 0;
  cv::Vec3f colour{0.2f, 0.4f, 0.8f};
};
struct Cylinder {
  Eigen::Vector2d centre;
  double radius_m = 0.05, height_m = 0.5;
  cv::Vec3f colour{0.1f, 0.1f, 0.1f};
};
struct Ball {  // sphere resting on the floor
  Eigen::Vector2d centre;
  double radius_m = 0.03;
  cv::Vec3f colour{0.1f, 0.5f, 1.0f};
};

// A moving obstacle (issue 10), stepped with the robot's physics (movers.hpp):
//  - "bounce" motion: starts at `position` with `velocity_mps` and reflects off
//    the static obstacles and the robot (a rolling ball, a robot vacuum);
//  - "path" motion: walks the `path` waypoints at `speed_mps`, back and forth
//    (or in a loop), heading along its way, and waits while it would come
//    nearer than `yield_m` to the robot (a person who does not walk into it).
// A Person is a pair of legs (cylinders `radius_m`, `height_m` high,
// `legSpacing_m` apart across its heading) swinging `stride_m` in a gait.
enum class MoverShape { Ball, Cylinder, Box, Person };
enum class MoverMotion { Bounce, Path };
struct Mover {
  MoverShape shape = MoverShape::Ball;
  MoverMotion motion = MoverMotion::Bounce;
  double radius_m = 0.10;          // ball, cylinder; person: one leg
  double height_m = 0.50;          // cylinder, box; person: the legs
  double sx_m = 0.30, sy_m = 0.30; // box footprint (sx along the heading)
  double legSpacing_m = 0.22, stride_m = 0.30;  // person
  cv::Vec3f colour{0.2f, 0.2f, 0.8f};  // BGR in [0,1]
  Eigen::Vector2d position{0, 0};      // bounce: initial centre (path: path[0])
  Eigen::Vector2d velocity_mps{0, 0};  // bounce
  std::vector<Eigen::Vector2d> path;   // path: at least two waypoints
  double speed_mps = 0.5;              // path
  bool loop = false;                   // path: after the last waypoint, on to the first (else walk back)
  double yield_m = 0.25;               // path: keeps this clearance from the robot by waiting
};

struct Lighting {
  Eigen::Vector3d direction{0.3, 0.2, -1.0};  // direction the light travels (world frame)
  double ambient = 0.45, diffuse = 0.55;
  double brightness = 1.0;     // global gain (dim light < 1)
  bool shadows = true;         // soft contact shadows / cast shadows on the floor
  double softness_m = 0.03;    // penumbra width of cast shadows on the floor
};

struct World {
  Floor floor;
  std::vector<Wall> walls;
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;
  std::vector<Ball> balls;
  std::vector<Mover> movers;  // object ids after the balls, in this order
  Lighting light;
  double noiseSigma = 2.0;  // sensor noise, grey levels (0..255)
};

struct RobotSpec {
  double radius_m = 0.12;      // circular footprint
  double maxV_mps = 0.5, maxW_radps = 2.0;
  double maxAcc_mps2 = 1.0, maxWAcc_radps2 = 4.0;
  double odomNoiseV = 0.02, odomNoiseW = 0.02;  // relative noise on integrated odometry
};

struct Scenario {
  std::string name, description;
  World world;
  CameraModel camera;
  RobotSpec robot;
  Pose2D start;
  LaserRig laserRig;        // Li's four laser pointers on the robot ("laser_rig"; off by default)
  OverheadCamera overhead;  // Li's ceiling camera over the arena ("overhead_camera"; off by default)
};

// Every built-in: the perception scenarios, then the closed-loop ones. Each is a
// JSON resource (resources/scenarios/builtin/NAME.json) compiled into the library.
std::vector<std::string> builtinScenarioNames();
// The scenarios of the perception evaluation (corridor ... ranging), unchanged since issue 6.
std::vector<std::string> perceptionScenarioNames();
// Cluttered rooms for closed-loop runs (issue 10): doorways, dead ends, legs,
// low objects, camouflage, dim light, moving obstacles.
std::vector<std::string> closedLoopScenarioNames();
std::optional<Scenario> builtinScenario(const std::string& name);
// NAME of a built-in scenario, "ranging:<distance_m>", "random:<seed>" or the path
// of a JSON scenario file; error names the problem.
std::optional<Scenario> loadScenario(const std::string& nameOrPath, std::string& error);
std::optional<Scenario> parseScenarioJson(const std::string& text, std::string& error);
std::string scenarioToJson(const Scenario& s);

// The camera of the built-in scenarios: 640x480, 70 deg horizontal FOV, k1 = -0.05,
// 0.20 m above the floor, pitched down 22 deg, 0.08 m ahead of the robot centre.
CameraModel defaultSimCamera();
// Clarke's ranging experiment (seed 003 sec. 9.1): five orange balls at bearings
// -60, -30, 0, 30, 60 deg, each `distance_m` (horizontally) from the camera's optical
// centre to the ball centre, seen by a wide-angle low camera. loadScenario also
// accepts "ranging:<distance_m>", e.g. "ranging:0.25".
Scenario rangingScenario(double distance_m);
// Random clutter (deterministic from the seed): a closed room 4..8 m a side with
// boxes, cylinders, balls and wall stubs, a random floor texture and lighting,
// and a start pose with free space ahead. loadScenario accepts "random:<seed>".
Scenario randomScenario(std::uint64_t seed);
const char* moverShapeName(MoverShape s);
const char* floorTextureName(FloorTexture t);

}  // namespace sightline::sim
