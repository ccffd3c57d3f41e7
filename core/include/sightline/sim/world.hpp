#pragma once
// The simulated world: a textured floor, walls, boxes, cylinders and balls,
// lit diffusely; a differential-drive robot; scenarios (built-in or JSON).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/common/types.hpp"
#include "sightline/geometry/camera_model.hpp"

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
};

std::vector<std::string> builtinScenarioNames();
std::optional<Scenario> builtinScenario(const std::string& name);
// NAME of a built-in scenario or path of a JSON scenario file; error names the problem.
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
const char* floorTextureName(FloorTexture t);

}  // namespace sightline::sim
