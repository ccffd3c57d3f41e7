#pragma once
// Li's four parallel laser pointers in the simulator (seed 001 fig. 15): each
// beam is cast against the world (floor, walls, boxes, cylinders, balls,
// movers) and where the camera sees the hit point a bright spot is added to
// the rendered image — a post-render step, the renderer itself is unchanged.
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/common/types.hpp"
#include "sightline/geometry/camera_model.hpp"
#include "sightline/geometry/four_spot.hpp"
#include "sightline/sim/movers.hpp"  // MoverPose complete: the default arguments below build a vector of it

namespace sightline::sim {


struct SurfaceHit {
  double t = 0;             // along the ray (metres for a unit direction)
  Eigen::Vector3d point;    // world frame
  Eigen::Vector3d normal;   // unit, facing the ray's origin
};
// The first surface a ray (world frame, `dir` unit) meets after `tMin`.
// `movers` are the movers' poses; empty = their starting poses.
std::optional<SurfaceHit> castRay(const World& world, const std::vector<MoverPose>& movers,
                                  const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tMin = 1e-6);

struct LaserSpot {
  int beam = 0;                   // 0..3 in four_spot.hpp's order
  std::optional<SurfaceHit> hit;  // nullopt: the beam meets nothing
  bool visible = false;           // the camera sees the hit point (in the image, not occluded)
  Eigen::Vector2d pixel{0, 0};    // projection of the hit point (valid when visible)
};
// Where the rig on the robot at `robot` puts its four spots and where the camera sees them.
std::vector<LaserSpot> laserSpots(const World& world, const CameraModel& cam, const LaserRig& rig,
                                  const Pose2D& robot, const std::vector<MoverPose>& movers = {});
// Adds the visible spots to `image` (rendered from `cam` at `robot`). No-op for a disabled rig.
void drawLaserSpots(cv::Mat3b& image, const World& world, const CameraModel& cam, const LaserRig& rig,
                    const Pose2D& robot, const std::vector<MoverPose>& movers = {});

}  // namespace sightline::sim
