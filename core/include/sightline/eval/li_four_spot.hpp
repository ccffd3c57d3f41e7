#pragma once
// Li et al.'s experiments (seed 001 sec. V) in the simulator:
//  - Table 2 (webcam and four laser projectors on the robot): a target at each
//    of the table's ground-truth points, its position measured by MIBDM from
//    the four spots found on the floor;
//  - Table 1 (webcam on the ceiling) and robot fixes: obstacles and the robot's
//    marker located in arena coordinates (eqs 8-11).
// Errors by the paper's metrics (eqs 23, 24).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sightline/geometry/four_spot.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::eval {

// One row of a paper table: its truth, its measurement and error, ours.
struct LiRow {
  std::string label;
  Eigen::Vector2d truth_cm{0, 0}, paper_cm{0, 0};
  double paperErr_cm = 0, paperErr_pct = 0;
  std::optional<Eigen::Vector2d> ours_cm;    // MIBDM with the pitch of the lines
  std::optional<Eigen::Vector2d> eq7_cm;     // eq 7 as printed (robot rig only)
  double err_cm = NAN, err_pct = NAN, eq7_pct = NAN;  // eqs 23, 24 (percent)
  bool inVisualDomain = false;
  std::string error;
};

struct LiRigRun {
  std::vector<LiRow> rows;
  FourSpotSearch spots;                       // on the empty floor (or the measured ones given)
  bool spotsMeasured = false;                 // the spots came from the caller, not the spot finder
  std::array<Eigen::Vector2d, 4> spotTruth{};  // projected beam hits
  double pitchTrue_deg = 0, pitchSpots_deg = 0, yawSpots_deg = 0;
  std::string error;  // "" when the spots were found
};

struct LiCeilingRun {
  std::vector<LiRow> rows;   // Table 1 obstacles
  std::vector<LiRow> robot;  // robot marker fixes (truth = the robot's pose)
  std::string error;
};

// The simulated set-ups: the Pioneer 3DX with webcam (the paper's intrinsics,
// eq 22, undistorted) 0.5 m up, pitched 17 deg, and the rig of four parallel
// pointers; and a 16 x 2.4 m hallway under a camera 2.8 m up.
sim::Scenario liRigScenario();
sim::Scenario liCeilingScenario();
// Table 2 at `s` (a scenario with a laser rig; the robot at its start pose).
// `pitchDrift_deg` tilts the camera by that much after the lines were built
// (the paper's vibration / load): the targets are seen by the drifted camera.
// `measured`: spot positions (pixels as seen) to build the lines from instead
// of finding them (a four-spot file: measured on a real rig, or by hand).
LiRigRun runLiTable2(const sim::Scenario& s, double pitchDrift_deg = 0,
                     const std::optional<FourSpots>& measured = std::nullopt);
// Table 1 and four robot poses at `s` (a scenario with an overhead camera).
LiCeilingRun runLiTable1(const sim::Scenario& s);
// The robot poses (arena coordinates, metres) runLiTable1 fixes.
std::vector<Eigen::Vector2d> liCeilingRobotPoses();

}  // namespace sightline::eval
