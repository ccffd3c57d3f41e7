#pragma once
// Li's ceiling camera (seed 001 sec. IV-1, fig. 2): a fixed camera over an
// arena, and the known floor rectangle (a tile) whose corners give the pair of
// parallel lines. Plain data; ceiling_camera.hpp renders and measures.
//
// Arena frame (the paper's): X along the camera's view (its yaw), Y across it
// from the left wall to the right. A world point (x, y) has X = x cos(yaw) +
// y sin(yaw), Y = leftWall_m - (-x sin(yaw) + y cos(yaw)).
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/geometry/camera_model.hpp"

namespace sightline::sim {

struct OverheadCamera {
  bool enabled = false;
  // Mount in the WORLD frame: x_m, y_m = position, height_m, yaw_deg = viewing
  // direction, pitch_deg = down from horizontal (90 = straight down).
  CameraModel camera;
  double leftWall_m = 0;                    // the left wall's world "left" coordinate (see above)
  double tileX_m = 1.0, tileY_m = 0.5;      // arena X of the tile's near edge, Y of its left line (D_PW_l)
  double tileLength_m = 0.6, tileWidth_m = 0.6;  // along X; across = 2 D_s
  double padSize_m = 0.04;                  // the corner marks drawn on the floor (2 mm high)
  cv::Vec3f padColour{0.1f, 0.9f, 0.1f};    // BGR: green
  cv::Vec3f markerColour{0.9f, 0.1f, 0.9f}; // BGR: magenta disc on the robot's footprint
  bool operator==(const OverheadCamera&) const = default;

  Eigen::Vector2d arenaFromWorld(const Eigen::Vector2d& w) const;
  Eigen::Vector2d worldFromArena(const Eigen::Vector2d& a) const;
};

}  // namespace sightline::sim
