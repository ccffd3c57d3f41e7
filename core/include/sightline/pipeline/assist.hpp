#pragma once
// Assisted driving: how much of the operator's forward speed to allow, from
// the floor contacts in the robot's path.
#include <vector>

#include "sightline/common/params.hpp"
#include "sightline/geometry/contact.hpp"

namespace sightline {

std::vector<ParamSpec> assistParams();
// 1 when the corridor ahead (|y| < half width) is clear beyond the slow-down
// distance, 0 at or inside the stop distance, linear in between.
double assistBrakeScale(const std::vector<FloorContact>& contacts, const ParamValues& params);

}  // namespace sightline
