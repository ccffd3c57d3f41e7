#pragma once
// Clarke ch. 8: each pixel's obstacle intensity divided by its cubed floor
// distance is a virtual force acting on the robot from that pixel's bearing.
#include <opencv2/core.hpp>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"
#include "sightline/geometry/ground_model.hpp"

namespace sightline {

struct ForceResult {
  double fx = 0, fy = 0;        // resultant repulsive force in the robot frame (points away from obstacles)
  double magnitude() const;
  double nearestObstacle_m = 0; // smallest range with intensity above the stop threshold (0 = none)
};

class ForceField {
 public:
  // intensity: fused obstacle intensity, frame size. Pixels that do not see the floor are ignored.
  static ForceResult resultant(const cv::Mat1f& intensity, const GroundModel& ground,
                               const ParamValues& params);
};

// Clarke's drive law: drive ahead at a fixed speed, steer with the force's
// lateral component, stop and rotate on the spot when too close.
Twist forceToCommand(const ForceResult& force, const ParamValues& params);

// Assisted-mode brake: 1 with nothing near, falling linearly to 0 at the stop
// distance (force.slow_distance_m .. force.stop_distance_m).
double brakeScale(const ForceResult& force, const ParamValues& params);

std::vector<ParamSpec> controlParams();

}  // namespace sightline
