// The planner registry: one line per planner in SIGHTLINE_PLANNERS; each
// planner's file defines `PlannerInfo <name>()`. The first is the default.
#include <algorithm>

#include "sightline/control/planner.hpp"

#define SIGHTLINE_PLANNERS(X) \
  X(forceFieldPlanner)        \
  X(gapWaypointPlanner)       \
  X(polarHistogramPlanner)

namespace sightline {

#define SIGHTLINE_DECLARE(fn) PlannerInfo fn();
SIGHTLINE_PLANNERS(SIGHTLINE_DECLARE)
#undef SIGHTLINE_DECLARE

const std::vector<PlannerInfo>& plannerRegistry() {
#define SIGHTLINE_ENTRY(fn) fn(),
  static const std::vector<PlannerInfo> all{SIGHTLINE_PLANNERS(SIGHTLINE_ENTRY)};
#undef SIGHTLINE_ENTRY
  return all;
}

const PlannerInfo* findPlanner(const std::string& name) {
  const auto& all = plannerRegistry();
  const auto it = std::find_if(all.begin(), all.end(), [&](const PlannerInfo& i) { return i.name == name; });
  return it == all.end() ? nullptr : &*it;
}

std::vector<ParamSpec> plannerParams() {
  const std::string g = "Planner (all)";
  std::vector<std::string> names;
  std::string list;
  for (const auto& i : plannerRegistry()) {
    names.push_back(i.name);
    list += "\n" + i.name + ": " + i.label + " (" + i.seed + ")";
  }
  std::vector<ParamSpec> s = {
      {"planner.kind", "Planner", "", ParamType::Choice, 0, 0, static_cast<double>(names.size() - 1), 1,
       "Which planner drives in autonomous mode." + list, g, names},
      {"planner.robot_radius_m", "Robot radius", "m", ParamType::Double, 0.12, 0.03, 1.0, 0.01,
       "Radius of the robot's circular footprint (D_H = twice this, Li et al.).", g, {}},
      {"planner.margin_m", "Safety margin", "m", ParamType::Double, 0.04, 0.0, 0.5, 0.01,
       "Kept between the footprint and any obstacle the map holds.", g, {}},
      {"planner.stop_clearance_m", "Stop clearance", "m", ParamType::Double, 0.08, 0.0, 1.0, 0.01,
       "Free travel of the footprint (from its edge, through the map, so the blind zone under the camera "
       "counts) below which the robot stops and rotates on the spot.", g, {}},
      {"planner.resume_clearance_m", "Resume clearance", "m", ParamType::Double, 0.4, 0.0, 2.0, 0.01,
       "Rotating on the spot continues, in the same direction, until the straight way ahead has this "
       "much free travel (hysteresis: no back-and-forth).", g, {}},
      {"planner.slow_clearance_m", "Slow from", "m", ParamType::Double, 0.25, 0.05, 3.0, 0.05,
       "Forward speed falls linearly from cruise at this free travel to a crawl at the stop clearance.", g, {}},
      {"planner.rotate_speed_radps", "Rotate speed", "rad/s", ParamType::Double, 1.6, 0.05, 5.0, 0.05,
       "Turn rate while rotating on the spot.", g, {}},
      {"planner.decel_mps2", "Braking deceleration", "m/s²", ParamType::Double, 0.8, 0.05, 5.0, 0.05,
       "Forward speed never exceeds what can stop within the free travel at this deceleration.", g, {}},
      {"planner.latency_s", "Loop latency", "s", ParamType::Double, 0.1, 0.0, 1.0, 0.01,
       "Time from a camera frame to the robot acting on it (frame period + control period + processing): "
       "the braking laws count the distance travelled meanwhile.", g, {}},
      {"planner.min_known_fraction", "Known ahead", "", ParamType::Double, 0.3, 0.0, 1.0, 0.05,
       "No forward motion unless at least this fraction of the footprint-wide path (first 0.5 m) is "
       "free in the map: an all-unknown way ahead is not driven into.", g, {}},
      {"planner.map_min_logodds", "Obstacle persistence", "log-odds", ParamType::Double, 1.2, 0.0, 3.5, 0.05,
       "A map cell counts as an obstacle once its evidence reaches this (one hit is 0.85 with the default "
       "map.hit_logodds): single-frame flicker such as a light tile does not brake the robot.", g, {}},
      {"planner.min_obstacle_height_m", "Minimum obstacle height", "m", ParamType::Double, 0.02, 0.0, 0.3, 0.005,
       "A map cell the current frame sees as obstacle only in a band thinner than an object of this height "
       "standing there (tile grout, a light tile) is not braked for; the verdict is kept when it passes "
       "under the camera. 0 = off. Low objects (a 1 cm cable) need this below their height.", g, {}},
      {"planner.memory_s", "Near-obstacle memory", "s", ParamType::Double, 5.0, 0.0, 60.0, 0.5,
       "Obstacles seen within 0.6 m of the footprint, and bumps, are kept this long even if later "
       "frames see floor there (a wall filling the image is easily learned as floor).", g, {}},
      {"planner.commit_s", "Turn commitment", "s", ParamType::Double, 3.0, 0.0, 30.0, 0.5,
       "Blocked again within this time of finishing a turn: keep turning the same way.", g, {}},
  };
  for (const auto& i : plannerRegistry()) {
    const auto own = i.params();
    s.insert(s.end(), own.begin(), own.end());
  }
  return s;
}

void addControlRenames(ParamTable& t) {
  t.addRename("force.stop_distance_m", "planner.stop_clearance_m");
  t.addRename("force.rotate_speed_radps", "planner.rotate_speed_radps");
  t.addRename("force.slow_distance_m", "planner.slow_clearance_m");
}

}  // namespace sightline
