#pragma once
// Scenario JSON fields for Li's four-spot rig and ceiling camera (seed 001):
// "laser_rig" and "overhead_camera" (resources/scenarios/README.md).
#include "sightline/sim/world.hpp"
#include "sim/json_reader.hpp"

namespace sightline::sim::detail {
void parseLiFields(ObjectReader& r, Scenario& s);
void liFieldsJson(const Scenario& s, json& j);
}  // namespace sightline::sim::detail
