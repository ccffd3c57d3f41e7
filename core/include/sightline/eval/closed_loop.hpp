#pragma once
// Closed-loop metrics of a simulated run (`sightline-cli run`), computed from
// the simulator's ground truth: the true pose and the world's obstacles. Only
// these metrics read the ground truth; perception and control never do.
//
// Metrics (summary.json):
//  sim_minutes        simulated time recorded, minutes
//  collisions         contact EVENTS: a contact starts when the robot's footprint
//                     touches an obstacle (clearance <= contact_m, or the simulator
//                     reports a collision) and a new event is counted only after the
//                     robot has separated by at least separation_m since the last one
//                     (so a robot pinned against a wall is one event, not hundreds)
//  first_collision_s  simulated time of the first event (null when none)
//  contact_s          total time in contact
//  distance_m         path length of the true pose
//  mean_speed_mps     distance_m / simulated time
//  max_speed_mps      highest true speed over one sample period
//  min_clearance_m    smallest ground-truth distance between the robot's footprint
//                     (a disc) and the nearest obstacle (0 at contact)
//  stuck_s            time in which motion was commanded (|v| > 0.02 m/s or
//                     |w| > 0.1 rad/s) but the robot did not move (< 0.01 m/s and
//                     < 0.02 rad/s) or was in contact
//  coverage_fraction  visited / reachable cells of a cell_m grid: reachable = cells
//                     whose centre the robot's footprint fits on, 4-connected to the
//                     start cell, inside the world's bounding box; visited = cells
//                     the robot's centre entered
//  wall_s             wall-clock seconds the run took
//  collision_causes   one entry per collision event (classifyCollisions): what was
//                     hit (nearest ground-truth obstacle point), whether that point
//                     (at the floor or up the obstacle's face) was in the
//                     camera's view from any pose of the last
//                     view_window_s, whether the robot's map held it then, and the
//                     cause: "planner" (the map held it and the robot still drove
//                     into it), "perception miss" (in view, not in the map), "out of
//                     view" (never in view in the window, not in the map)
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sightline/common/types.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::eval {

struct ClosedLoopConfig {
  double cell_m = 0.25;
  double contact_m = 0.002;
  double separation_m = 0.05;
};

struct TrajectorySample {
  double t_s = 0;
  Pose2D pose;              // true pose
  Twist velocity;           // true velocity over the last sample period
  Twist commanded;          // what the control loop sent
  bool contact = false;
  // Drive mode and planner as indices into the recorder's name table
  // (ClosedLoopRecorder::name): a 60-minute run holds 72 000 samples, and two
  // strings each made them 136 bytes instead of 80.
  std::uint8_t mode = 0, planner = 0;
};

// Why one collision happened (ground truth only, for the evaluation).
struct CollisionCause {
  double t_s = 0;
  Eigen::Vector2d robot{0, 0}, hit{0, 0};  // true robot centre; nearest obstacle point (world)
  std::string obstacle;                    // "wall", "box", "cylinder", "ball", "mover"
  bool inView = false, inMap = false;
  std::string cause;                       // "planner" | "perception miss" | "out of view"
};

// What the classification asks of the robot's camera and map, in the robot frame.
struct CollisionProbe {
  std::function<bool(double x_m, double y_m, double z_m)> inView;  // a point is in the camera's view
  std::function<bool(double x_m, double y_m)> inMap;   // the current map holds an obstacle there
  double view_window_s = 3.0;
};

struct ClosedLoopSummary {
  double sim_minutes = 0;
  int collisions = 0;
  std::optional<double> first_collision_s;
  double contact_s = 0, distance_m = 0, mean_speed_mps = 0, max_speed_mps = 0;
  double min_clearance_m = 0, stuck_s = 0, coverage_fraction = 0, wall_s = 0;
  std::vector<CollisionCause> causes;
};

// Ground-truth distance from a disc of `radius_m` at (x, y) to the nearest
// obstacle of the world (walls, boxes, cylinders, balls); negative = overlap.
double footprintClearance_m(const sim::World& world, double x_m, double y_m, double radius_m);

class ClosedLoopRecorder {
 public:
  ClosedLoopRecorder(const sim::World& world, double robotRadius_m, const Pose2D& start, ClosedLoopConfig cfg = {});
  // One sample per control tick, in time order. `simCollision`: the simulator's own contact flag.
  void record(double t_s, const Pose2D& truePose, const Twist& commanded, bool simCollision, const std::string& mode,
              const std::string& planner);
  ClosedLoopSummary summary(double wall_s) const;
  // Moving obstacles: distance from a world floor point to the nearest one (large if none).
  // Counted as obstacles for contact, clearance and causes from the next sample on.
  void setMoverDistance(std::function<double(double x_m, double y_m)> f) { moverDistance_ = std::move(f); }
  // Classifies every collision event not classified yet (call after each record()).
  void classifyCollisions(const CollisionProbe& probe);
  const std::deque<TrajectorySample>& samples() const { return samples_; }
  const std::string& name(std::uint8_t index) const { return names_.at(index); }  // a sample's mode / planner
  const std::vector<Eigen::Vector2d>& collisionPoints() const { return collisionAt_; }
  int reachableCells() const { return reachable_; }

  // Each returns "" or an error naming the file.
  std::string writeSummaryJson(const std::string& path, double wall_s) const;
  std::string writeTrajectoryCsv(const std::string& path) const;
  // Top-down map: obstacles, reachable cells, the path, collisions as red crosses.
  std::string writeTrajectoryPng(const std::string& path) const;

 private:
  int cellIndex(double x_m, double y_m) const;  // -1 outside the grid
  void floodReachable(const Pose2D& start);
  double clearanceAt(double x_m, double y_m) const;  // static + movers
  CollisionCause classify(std::size_t event, const CollisionProbe& probe) const;
  const sim::World& world_;
  double radius_m_;
  ClosedLoopConfig cfg_;
  double minX_ = 0, minY_ = 0;
  int cols_ = 0, rows_ = 0, reachable_ = 0;
  std::vector<std::uint8_t> cellReachable_, cellVisited_;
  std::uint8_t nameIndex(const std::string& name);
  std::deque<TrajectorySample> samples_;  // grows in blocks: no reallocation copies over a long run
  std::vector<std::string> names_;  // modes and planners seen, in order of first use
  std::vector<Eigen::Vector2d> collisionAt_;
  std::vector<double> collisionTimes_;
  std::vector<CollisionCause> causes_;
  std::function<double(double, double)> moverDistance_;
  double minClearance_m_ = 1e9, contact_s_ = 0, stuck_s_ = 0, distance_m_ = 0, maxSpeed_ = 0;
  bool inContact_ = false, separated_ = true;
};

}  // namespace sightline::eval
