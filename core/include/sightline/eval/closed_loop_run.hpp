#pragma once
// One closed-loop run headless on the Qt-free session in simulated time
// (`sightline-cli run` and the closed-loop report): camera -> perception ->
// planner -> arbiter -> link -> simulated robot, scored by ClosedLoopRecorder
// with every collision classified (closed_loop.hpp, collision_causes).
#include <functional>
#include <memory>
#include <string>

#include "sightline/control/arbiter.hpp"
#include "sightline/eval/closed_loop.hpp"
#include "sightline/session/live_session.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::eval {

struct ClosedLoopRunSpec {
  session::SessionOptions session;  // scenario, seed, camera size, --set assignments (stepped is forced)
  double minutes = 1.0;
  DriveMode mode = DriveMode::Autonomous;
  // Manual / assisted: the operator's command at each control tick (simulated seconds).
  std::function<Twist(double t_s)> operatorInput;
  std::function<void(long long done, long long total)> progress;  // per tick (optional)
  // Record into session.recordDir only from this simulated time on (0: from
  // the start): a late collision of a long run without its hours of frames.
  double recordFrom_s = 0;
};

struct ClosedLoopRun {
  std::string error;    // non-empty: nothing ran (bad scenario, options)
  std::string planner;  // planner.kind used
  std::unique_ptr<sim::Scenario> scenario;        // keeps the recorder's world alive
  std::unique_ptr<ClosedLoopRecorder> recorder;
  double wall_s = 0;
  ClosedLoopSummary summary() const { return recorder->summary(wall_s); }
  // DIR/summary.json, trajectory.csv, trajectory.png; "" or an error naming the file.
  std::string write(const std::string& dir) const;
};

ClosedLoopRun runClosedLoop(const ClosedLoopRunSpec& spec);

}  // namespace sightline::eval
