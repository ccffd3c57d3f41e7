#pragma once
// Assisted driving: the operator steers, the software keeps the footprint off
// everything the local map holds. Per frame the pipeline publishes a
// ClearanceEnvelope (free travel along a fan of arcs); the arbiter limits the
// operator's speed by time to contact along the commanded arc.
#include <vector>

#include "sightline/common/params.hpp"
#include "sightline/control/clearance.hpp"
#include "sightline/control/nav_world.hpp"

namespace sightline {

std::vector<ParamSpec> assistParams();
BrakeRule assistBrakeRule(const ParamValues& params);
// The envelope over `world` (the planners' obstacle view: persistent map
// cells and the near-obstacle memory) for the assist.* footprint and rule.
ClearanceEnvelope assistEnvelope(const NavWorld& world, const ParamValues& params);
// Straight-ahead forward speed factor in [0,1]: 1 with free travel beyond the
// slow-down distance, 0 at or inside the stop distance (for display).
double assistBrakeScale(const ClearanceEnvelope& envelope, const ParamValues& params);

}  // namespace sightline
