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
  double nearestObstacle_m = 0; // smallest range with intensity above the stop threshold (0 = none);
                                // the planner host replaces it by the nearest floor contact
};

class ForceField {
 public:
  // intensity: fused obstacle intensity, frame size. Pixels that do not see the floor are ignored.
  static ForceResult resultant(const cv::Mat1f& intensity, const GroundModel& ground,
                               const ParamValues& params);
};

// The force field's own parameters (group "Force field (Clarke ch. 8)"),
// the planners' shared ones and each planner's: the whole control table.
std::vector<ParamSpec> forceFieldParams();
std::vector<ParamSpec> controlParams();
// Old keys of moved parameters, so older presets still load.
void addControlRenames(ParamTable& t);

}  // namespace sightline
