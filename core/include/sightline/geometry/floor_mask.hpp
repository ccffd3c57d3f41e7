#pragma once
// The floor-visible mask: which pixels of a ground model see the floor.
#include <limits>

#include <opencv2/core.hpp>

#include "sightline/geometry/ground_model.hpp"

namespace sightline {

// 255 where the pixel centre's ray meets the floor (below the horizon) at a
// range (from the robot origin) of at most maxRange_m, else 0.
cv::Mat1b floorVisibleMask(const GroundModel& ground,
                           double maxRange_m = std::numeric_limits<double>::infinity());

}  // namespace sightline
