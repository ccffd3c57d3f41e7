// sightline-cli run: the whole loop headless (camera -> perception -> planner ->
// arbiter -> link -> simulated robot) in simulated time, as fast as the machine
// allows; writes summary.json, trajectory.csv and trajectory.png (see
// eval/closed_loop.hpp for what each metric means).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <opencv2/core.hpp>
#include <optional>

#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/eval/closed_loop_run.hpp"

namespace sightline::cli {
namespace {

std::optional<DriveMode> parseMode(const std::string& s) {
  if (s == "manual") return DriveMode::Manual;
  if (s == "assisted") return DriveMode::Assisted;
  if (s == "autonomous") return DriveMode::Autonomous;
  return std::nullopt;
}

// --hold V [W]: the operator's command for the whole run.
void holdOperator(const std::vector<double>& hold, eval::ClosedLoopRunSpec& spec) {
  if (hold.empty()) return;
  const Twist held{hold[0], hold.size() > 1 ? hold[1] : 0.0};
  spec.operatorInput = [held](double) { return held; };
}

int run(int argc, char** argv) {
  CLI::App app{"Run the closed loop headless in simulated time and score it", "run"};
  session::SessionOptions opt;
  opt.stepped = true;
  opt.simLink = "direct";
  double minutes = 0;
  int threads = 1;
  std::string planner, modeName = "autonomous", out, groundLutFile;
  std::vector<double> hold;
  app.add_option("--scenario", opt.scenario, "built-in scenario name, JSON scenario file or assisted:SEED (a room of "
                                             "run-report's assisted sweep)")->required();
  app.add_option("--minutes", minutes, "simulated minutes to run")->required()->check(CLI::Range(0.001, 1440.0));
  app.add_option("--planner", planner, "planner (sets planner.kind)");
  app.add_option("--seed", opt.seed, "simulator noise seed (same seed, same run)");
  app.add_option("--preset", opt.preset, "parameter preset (JSON)");
  app.add_option("--set", opt.assignments, "override one parameter, KEY=VALUE (repeatable)");
  app.add_option("--link", opt.simLink, "direct (in-process, deterministic) | arcos (loopback ARCOS, not bit-exact)")
      ->check(CLI::IsMember({"direct", "arcos"}));
  app.add_option("--mode", modeName, "manual | assisted | autonomous")->check(CLI::IsMember({"manual", "assisted", "autonomous"}));
  app.add_option("--hold", hold, "the operator holds V [W] (m/s, rad/s) for the whole run (manual, assisted)")
      ->expected(1, 2)->check(CLI::Range(-2.0, 2.0));
  app.add_option("--width", opt.width, "camera width, pixels (with --height)")->check(CLI::Range(32, 4096));
  app.add_option("--height", opt.height, "camera height, pixels (with --width)")->check(CLI::Range(24, 4096));
  app.add_option("--fps", opt.fps, "camera frames per simulated second")->check(CLI::Range(1.0, 240.0));
  app.add_option("--ground-lut", groundLutFile, "Clarke's lookup table (calibrate lut); sets ground.model=lut");
  app.add_option("--threads", threads, "OpenCV worker threads (1 = one core, as bench_run measures; 0 = OpenCV's default)")
      ->check(CLI::Range(0, 64));
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--record", opt.recordDir,
                 "also record the run into DIR (images/, camera.yaml, poses.csv, commands.csv, link.jsonl, "
                 "params.json; times in simulated seconds): `sightline --source DIR` replays it");
  double recordFrom = 0;
  app.add_option("--record-from", recordFrom,
                 "with --record: start recording at this simulated second (a late event of a long run without "
                 "all its frames)")->check(CLI::Range(0.0, 1440.0 * 60));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail("run", e.what()), 2;  // one line, not CLI11's two
  }
  if ((opt.width == 0) != (opt.height == 0)) return fail("run", "--width and --height go together"), 2;
  if (recordFrom > 0 && opt.recordDir.empty()) return fail("run", "--record-from needs --record DIR"), 2;
  cv::setNumThreads(threads == 0 ? -1 : threads);
  const bool hasPlannerKey = builtinParamTable().find("planner.kind") != nullptr;
  if (!planner.empty()) {
    if (!hasPlannerKey)
      return fail("run", "--planner needs the parameter planner.kind, which this build does not have "
                         "(its only planner is the force field)"), 2;
    opt.assignments.push_back("planner.kind=" + planner);
  }
  const std::string scenarioName = opt.scenario;
  RemoveOnExit tempScenario;  // assisted:SEED's scenario file
  if (const std::string err = materialiseAssisted(opt.scenario, tempScenario.path); !err.empty()) return fail("run", err), 2;
  if (!groundLutFile.empty()) {
    std::string err;
    const auto scenario = loadScenario(opt.scenario, err);
    if (!scenario) return fail("run", err), 2;
    const int w = opt.width ? opt.width : scenario->camera.width, h = opt.height ? opt.height : scenario->camera.height;
    if (err = useGroundLut(groundLutFile, w, h, opt.assignments); !err.empty()) return fail("run", err), 2;
  }
  eval::ClosedLoopRunSpec spec;
  spec.session = opt;
  spec.minutes = minutes;
  spec.recordFrom_s = recordFrom;
  spec.mode = *parseMode(modeName);
  holdOperator(hold, spec);
  std::optional<Progress> progress;
  spec.progress = [&](long long done, long long total) {
    if (!progress) progress.emplace("run " + scenarioName, total);
    progress->update(done);
  };
  const eval::ClosedLoopRun r = eval::runClosedLoop(spec);
  if (!r.error.empty()) return fail("run", r.error), 2;
  if (progress) progress->finish();
  if (const std::string err = makeDirs(out); !err.empty()) return fail("run", err);
  if (const std::string err = r.write(out); !err.empty()) return fail("run", err);
  const eval::ClosedLoopSummary s = r.summary();
  std::fprintf(stderr, "run: %.2f sim min in %.1f s wall (%.1fx real time), %d collisions, %.1f m, coverage %.2f\n",
               s.sim_minutes, r.wall_s, r.wall_s > 0 ? s.sim_minutes * 60 / r.wall_s : 0.0, s.collisions, s.distance_m,
               s.coverage_fraction);
  for (const auto& c : s.causes)
    std::fprintf(stderr, "  collision at %.1f s: %s (%s, in view %s, in map %s)\n", c.t_s, c.cause.c_str(),
                 c.obstacle.c_str(), c.inView ? "yes" : "no", c.inMap ? "yes" : "no");
  return 0;
}

Register reg({"run", "run the closed loop headless on a simulated scenario (simulated time); score it", run});

}  // namespace
}  // namespace sightline::cli
