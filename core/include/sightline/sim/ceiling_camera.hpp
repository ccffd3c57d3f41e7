#pragma once
// Li's ceiling-camera mode in the simulator (seed 001 sec. IV-1, eqs 8-11):
// the overhead camera renders the arena (the world plus the tile's corner
// pads and a marker disc on the robot's footprint, added to a copy of the
// world), the pads give the parallel lines, and the robot marker and the
// obstacles are found in the image and turned into arena coordinates.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/geometry/four_spot.hpp"
#include "sightline/sim/overhead_camera.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::sim {

// The world the ceiling camera sees: `world` plus the four pads (2 mm high) and,
// if `robot`, a marker disc of `robotRadius_m` (2 mm high) under the robot.
World overheadWorld(const World& world, const OverheadCamera& oc, const std::optional<Pose2D>& robot,
                    double robotRadius_m);
cv::Mat3b renderOverhead(const World& world, const OverheadCamera& oc, const std::optional<Pose2D>& robot,
                         double robotRadius_m, std::uint64_t noiseSeed = 0);
// The tile corners' world positions in four_spot.hpp's order.
std::array<Eigen::Vector2d, 4> tileCornersWorld(const OverheadCamera& oc);

struct CeilingCalibration {
  std::optional<Mibdm> mibdm;  // in undistorted pixels
  CeilingFrame frame;
  FourSpotSearch search;
  std::string error;
};
// Finds the four pads in `image` (ROIs around where the camera should see them).
CeilingCalibration calibrateCeiling(const cv::Mat3b& image, const OverheadCamera& oc);

struct ArenaFix {
  std::optional<Eigen::Vector2d> arena;  // arena coordinates, metres
  bool inVisualDomain = false;
  int pixels = 0;
  std::string error;
};
// The robot's marker disc: its outline mapped to the arena, a circle fitted.
ArenaFix locateRobot(const cv::Mat3b& image, const CeilingCalibration& cal, const OverheadCamera& oc);
// Obstacles: regions differing from `empty` (the arena without them, robot
// marker excluded), each reported at the midpoint of its bottom line (the paper).
std::vector<ArenaFix> locateObstacles(const cv::Mat3b& image, const cv::Mat3b& empty, const CeilingCalibration& cal,
                                      const OverheadCamera& oc, int minArea_px = 40);
// Bottom-line midpoints (pixels) of the regions where `image` differs from `empty`.
std::vector<Eigen::Vector2d> changedRegionFeet(const cv::Mat3b& image, const cv::Mat3b& empty, int minArea_px,
                                               const cv::Mat1b& exclude = {});

}  // namespace sightline::sim
