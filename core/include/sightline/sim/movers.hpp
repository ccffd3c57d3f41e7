#pragma once
// Moving obstacles (World::movers): their state, stepping and footprints.
// Deterministic: the motion depends only on the world, the time steps and the
// robot's positions. Movers pass through each other; they bounce off (Bounce)
// or wait for (Path) the robot and never overlap it.
#include <vector>

#include <Eigen/Core>

#include "sightline/sim/world.hpp"

namespace sightline::sim {

struct MoverPose {
  Eigen::Vector2d centre{0, 0};
  double heading_rad = 0;  // direction of travel (a box's x axis, a person's facing)
  double gait_rad = 0;     // person: phase of the leg swing
};

// One solid piece of a mover at a pose: a vertical cylinder, a box or a ball
// resting on the floor (a person is two leg cylinders).
struct MoverPart {
  MoverShape kind = MoverShape::Cylinder;  // Ball, Cylinder or Box
  Eigen::Vector2d centre{0, 0};
  double radius_m = 0;       // ball, cylinder
  double hx_m = 0, hy_m = 0; // box half sizes
  double yaw_rad = 0;        // box
  double height_m = 0;
};
std::vector<MoverPart> moverParts(const Mover& m, const MoverPose& p);
// Distance from a floor point to a part's footprint (0 inside).
double partDistance(const MoverPart& part, const Eigen::Vector2d& p);
// Distance from a floor point to the nearest static obstacle footprint (walls,
// boxes, cylinders, balls); large when the world is empty.
double staticObstacleDistance(const World& world, const Eigen::Vector2d& p);

class MovingObstacles {
 public:
  explicit MovingObstacles(const World& world);
  // Advances every mover by dt; the robot (a disc) is an obstacle for them.
  void step(double dt_s, const Eigen::Vector2d& robot, double robotRadius_m);
  const std::vector<MoverPose>& poses() const { return poses_; }
  bool empty() const { return poses_.empty(); }
  // True if in the last step a mover hit the robot (and bounced off it).
  bool struckRobot() const { return struck_; }
  // Distance from a floor point to the nearest mover footprint (large if none).
  double distance(const Eigen::Vector2d& p) const;
  bool discCollides(const Eigen::Vector2d& p, double radius_m) const { return distance(p) < radius_m; }

 private:
  struct State {
    Eigen::Vector2d velocity{0, 0};  // bounce
    int segment = 0;                 // path: current segment (from waypoint `segment`)
    double along_m = 0;              // path: distance along it
    int direction = 1;               // path: +1 forward, -1 walking back
    double travelled_m = 0;          // for the gait
  };
  void stepBounce(std::size_t i, double dt, const Eigen::Vector2d& robot, double robotR);
  void stepPath(std::size_t i, double dt, const Eigen::Vector2d& robot, double robotR);
  MoverPose pathPose(std::size_t i, const State& s) const;
  double robotClearance(std::size_t i, const MoverPose& p, const Eigen::Vector2d& robot, double robotR) const;

  const World* world_;
  std::vector<State> state_;
  std::vector<MoverPose> poses_;
  bool struck_ = false;
};

}  // namespace sightline::sim
