#pragma once
// The closed-loop report (issue 10): planner x scenario runs, a random-clutter
// sweep and an assisted-mode sweep, written as docs/closed_loop.md with one
// trajectory figure per run, beside the seeds' closed-loop figures.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sightline/sim/world.hpp"

namespace sightline::eval {

struct ClosedLoopReportSpec {
  std::vector<std::string> planners;   // planner.kind values ({} = every registered planner)
  std::vector<std::string> scenarios;  // ({} = sim::closedLoopScenarioNames())
  double minutes = 1.0;                // per planner x scenario run
  int randomCount = 5;                 // random:SEED scenarios, default planner
  double randomMinutes = 1.0;
  int assistedRuns = 5;                // operator holding forward, assisted mode
  double assistedSeconds = 20.0;
  int width = 320, height = 240;       // simulated camera
  std::uint64_t seed = 1;
  std::vector<std::string> assignments;  // --set KEY=VALUE for every run
  std::function<void(const std::string&)> log;  // one line per finished run (optional)
};

// Writes OUT/closed_loop.md and OUT/figures/closed_loop/*.png; "" or an error.
std::string writeClosedLoopReport(const ClosedLoopReportSpec& spec, const std::string& outDir);

// The assisted sweep's rooms: random:SEED with the robot 0.7..1.8 m from one of
// its obstacles, facing it (the report's assisted run i is seed kAssistedFirstSeed + i;
// `run --scenario assisted:SEED` reruns one).
constexpr std::uint64_t kAssistedFirstSeed = 1000;
std::optional<sim::Scenario> assistedScenario(std::uint64_t seed, std::string& err);

}  // namespace sightline::eval
