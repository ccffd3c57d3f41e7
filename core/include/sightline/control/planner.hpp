#pragma once
// Autonomous planners behind one interface, chosen by `planner.kind`.
//
// A planner turns what one frame saw (contacts, fused intensity, ground model)
// and what the robot-centred local map remembers (obstacles that left the view)
// into a desired (v, w), and reports its internals for drawing. Every planner's
// wish then passes the shared safety governor (PlannerHost): it never drives
// the footprint forward into what the map holds, into an all-unknown path, or
// onto an empty view that follows a near obstacle, and it stops and rotates —
// committed to one direction until clear — when the way ahead is shut.
//
// Adding a planner: one file defining `PlannerInfo <name>Planner()` and one
// line in the SIGHTLINE_PLANNERS list of planner_registry.cpp.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"
#include "sightline/control/force_field.hpp"
#include "sightline/control/nav_world.hpp"
#include "sightline/geometry/contact.hpp"
#include "sightline/geometry/ground_model.hpp"
#include "sightline/mapping/local_map.hpp"
#include "sightline/mapping/occupancy_grid.hpp"

namespace sightline {

// What the robot reports about itself (over the link, or derived from odometry).
struct RobotState {
  bool bumped = false, stalled = false;   // bumper / motor stall flags
  std::optional<Twist> measured;          // measured velocity, if known
  std::optional<Pose2D> odomPose;         // odometry pose at the frame
  double t_s = 0;                         // the frame's capture time
};

struct PlannerInput {
  const std::vector<FloorContact>* contacts = nullptr;  // this frame's floor contacts
  const cv::Mat1f* intensity = nullptr;                 // this frame's fused obstacle intensity
  const cv::Mat1b* obstacleMask = nullptr;              // this frame's obstacle mask (255 obstacle); may be null
  const GroundModel* ground = nullptr;
  const OccupancyGrid* map = nullptr;                   // robot-centred local map
  const LocalMap* localMap = nullptr;                   // its evidence (persistence); may be null
  RobotState robot;
};

// Li et al. (001 Fig. 5): a free gap between obstacles / walls at some depth.
struct PlannerGap {
  double leftBearing_rad = 0, rightBearing_rad = 0;  // edges as seen from the robot
  double width_m = 0;                                // lateral width at its depth
  double depth_m = 0;                                // x of the obstacle row that bounds it
  bool passable = false;                             // width > D_H
  bool chosen = false;
};

// Bonin-Font & Ortiz (004 §3): one polar sector of the semicircular ROI.
struct PlannerSector {
  double from_rad = 0, to_rad = 0;  // bearing span (from < to)
  double count = 0;                 // obstacle evidence in the sector (contact points / cells)
  double range_m = 0;               // nearest obstacle in the sector (ROI radius if none)
  bool free = false;
};

struct PlannerForce {  // force field: per-bearing push, for drawing
  double bearing_rad = 0, magnitude = 0;
};

struct PlannerOutput {
  std::string planner;          // registry name
  Twist desired;                // the planner's own wish, before the governor
  Twist command;                // what the governor lets through (sent in autonomous mode)
  std::string state;            // "cruise", "stop-and-rotate left", "wall follow", ...
  double clearAhead_m = 0;      // free travel of the footprint along the commanded arc
  double heading_rad = 0;       // steering direction the planner aimed at
  int freerSide = 1;            // +1 left, -1 right: where the map is freer (bump recovery turns there)
  // Internals for drawing (each planner fills its own):
  ForceResult force;            // force field resultant
  std::vector<PlannerForce> forces;
  std::vector<PlannerGap> gaps;
  std::optional<FloorPoint> waypoint;
  std::vector<PlannerSector> sectors;
};

class Planner {
 public:
  virtual ~Planner() = default;
  // The planner's wish; `world` is the shared obstacle view built for this frame.
  // Sets out.desired, out.heading_rad and its internals.
  virtual void plan(const PlannerInput& in, const NavWorld& world, const ParamValues& p, PlannerOutput& out) = 0;
  virtual void reset() {}
};

struct PlannerInfo {
  std::string name, label, seed;
  std::function<std::unique_ptr<Planner>()> make;
  std::function<std::vector<ParamSpec>()> params;  // this planner's own group
};

const std::vector<PlannerInfo>& plannerRegistry();
const PlannerInfo* findPlanner(const std::string& name);
// planner.kind, the shared governor's parameters and every planner's own.
std::vector<ParamSpec> plannerParams();

// Governor settings from the "planner.*" keys.
struct GovernorSettings {
  double robotRadius_m = 0.12, margin_m = 0.04;
  double stopClearance_m = 0.08, slowClearance_m = 0.8, resumeClearance_m = 0.35;
  double rotate_radps = 0.8, decel_mps2 = 0.8, lookahead_m = 1.5;
  double latency_s = 0.1;  // camera frame + control period + processing: travelled before the loop reacts
  double knownAhead_m = 0.5, minKnownFraction = 0.3;
  double mapMinLogOdds = 1.2, memory_s = 5.0, memoryRange_m = 0.6;
  double commit_s = 3.0;
  double minHeight_m = 0.02;
  static GovernorSettings fromParams(const ParamValues& p);
};

// Runs the chosen planner on each frame and applies the governor. Stateful
// (obstacle memory, rotate commitment); one per pipeline.
class PlannerHost {
 public:
  PlannerHost();
  ~PlannerHost();
  PlannerOutput step(const PlannerInput& in, const ParamValues& p);
  void reset();
  const NavWorld& world() const { return world_; }

 private:
  struct Memory;
  struct Heights;
  bool flatObstacle(const PlannerInput& in, const GovernorSettings& g, const RobotProjector& project, double x_m,
                    double y_m);
  void buildWorld(const PlannerInput& in, const GovernorSettings& g);
  void govern(const PlannerInput& in, const GovernorSettings& gIn, PlannerOutput& out);
  std::string kind_;
  std::unique_ptr<Planner> planner_;
  NavWorld world_;
  std::unique_ptr<Memory> memory_;
  std::unique_ptr<Heights> heights_;
  int rotateDir_ = 0;              // +1 left, -1 right, 0 not rotating
  int lastRotateDir_ = 0;
  double lastRotateEnd_s_ = -1e9;
  double rotateTurned_rad_ = 0;           // heading turned in the current stop-and-rotate
  std::optional<double> rotateLastTheta_;  // odometry heading at the previous frame while rotating
  double creepLeft_m_ = 0;                 // > 0: creeping after two fruitless full turns
  std::optional<Pose2D> creepLast_;
};

}  // namespace sightline
