// sightline-cli run-report: the closed-loop report (planner x scenario,
// random clutter, assisted sweep) into OUT/closed_loop.md + figures.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/eval/closed_loop_report.hpp"

namespace sightline::cli {
namespace {

int runReport(int argc, char** argv) {
  CLI::App app{"Write the closed-loop report (docs/closed_loop.md and figures)", "run-report"};
  eval::ClosedLoopReportSpec spec;
  std::string out;
  app.add_option("--out", out, "output folder (docs)")->required();
  app.add_option("--minutes", spec.minutes, "simulated minutes per planner x scenario run")
      ->check(CLI::Range(0.001, 1440.0));
  app.add_option("--planner", spec.planners, "planner(s) to run (default: all)");
  app.add_option("--scenario", spec.scenarios, "scenario(s) to run (default: the closed-loop built-ins)");
  app.add_option("--random", spec.randomCount, "random:SEED scenarios (seeds 1..N)")->check(CLI::Range(0, 10000));
  app.add_option("--random-minutes", spec.randomMinutes, "simulated minutes per random scenario")
      ->check(CLI::Range(0.001, 1440.0));
  app.add_option("--assisted", spec.assistedRuns, "assisted-mode runs (operator holding forward)")
      ->check(CLI::Range(0, 10000));
  app.add_option("--assisted-seconds", spec.assistedSeconds, "simulated seconds per assisted run")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--width", spec.width, "camera width, pixels")->check(CLI::Range(32, 4096));
  app.add_option("--height", spec.height, "camera height, pixels")->check(CLI::Range(24, 4096));
  app.add_option("--seed", spec.seed, "simulator noise seed");
  app.add_option("--set", spec.assignments, "override one parameter for every run, KEY=VALUE (repeatable)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail("run-report", e.what()), 2;
  }
  spec.log = [](const std::string& line) { std::fprintf(stderr, "run-report: %s\n", line.c_str()); };
  if (const std::string err = eval::writeClosedLoopReport(spec, out); !err.empty()) return fail("run-report", err);
  std::fprintf(stderr, "run-report: wrote %s/closed_loop.md\n", out.c_str());
  return 0;
}

Register reg({"run-report", "write the closed-loop report (planner x scenario, random clutter, assisted sweep)",
              runReport});

}  // namespace
}  // namespace sightline::cli
