#pragma once
// `sightline-cli four-spot`: the two tables (cmd_four_spot_tables.cpp).
#include <string>

#include "sightline/sim/world.hpp"

namespace sightline::cli {

// Li et al.'s Table 2 in scenario `s` (laser rig), the camera tilted by
// `drift_deg` after the lines were built; `spotsIn` / `spotsOut`: a four-spot
// file to build the lines from / to write the spots used to ("" = none).
// 0, 2 when a point inside the visual domain is beyond 5 %, 1 on error (printed).
int table2(const sim::Scenario& s, double drift_deg, const std::string& spotsIn, const std::string& spotsOut);
// Table 1 and the robot fixes in scenario `s` (overhead camera); 0, 2 when a
// fix is beyond 2 cm, 1 on error (printed).
int table1(const sim::Scenario& s);

}  // namespace sightline::cli
