// The closed-loop report (closed_loop_report.hpp): runs, figures, markdown.
#include "sightline/eval/closed_loop_report.hpp"

#include <cctype>
#include <cmath>
#include <optional>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "sightline/control/planner.hpp"
#include "sightline/eval/closed_loop_run.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::eval {
namespace fs = std::filesystem;
namespace {

struct Row {
  std::string planner, scenario, figure;
  ClosedLoopSummary s;
};

std::string fixed(double v, int digits) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << v;
  return o.str();
}

std::string safeName(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return s;
}

std::string causesText(const ClosedLoopSummary& s) {
  std::string t;
  for (const auto& c : s.causes) t += (t.empty() ? "" : "; ") + fixed(c.t_s, 1) + " s " + c.obstacle + ": " + c.cause;
  return t.empty() ? "-" : t;
}

// One run; its figure copied to OUT/figures/closed_loop/<name>.png.
std::string runOne(const ClosedLoopReportSpec& spec, ClosedLoopRunSpec r, const std::string& figName,
                   const std::string& outDir, Row& row) {
  r.session.width = spec.width;
  r.session.height = spec.height;
  r.session.seed = spec.seed;
  r.session.simLink = "direct";
  for (const auto& a : spec.assignments) r.session.assignments.push_back(a);
  const ClosedLoopRun run = runClosedLoop(r);
  if (!run.error.empty()) return r.session.scenario + ": " + run.error;
  const std::string tmp = (fs::temp_directory_path() / ("sightline_cl_" + safeName(figName))).string();
  std::error_code ec;
  fs::create_directories(tmp, ec);
  if (auto e = run.write(tmp); !e.empty()) return e;
  const fs::path fig = fs::path(outDir) / "figures" / "closed_loop" / (safeName(figName) + ".png");
  fs::copy_file(fs::path(tmp) / "trajectory.png", fig, fs::copy_options::overwrite_existing, ec);
  fs::remove_all(tmp, ec);
  if (ec) return "cannot write '" + fig.string() + "'";
  row.planner = run.planner;
  row.scenario = run.scenario->name;
  row.figure = "figures/closed_loop/" + fig.filename().string();
  row.s = run.summary();
  if (spec.log)
    spec.log(row.planner + " " + row.scenario + ": " + std::to_string(row.s.collisions) + " collisions, " +
             fixed(row.s.mean_speed_mps, 2) + " m/s, coverage " + fixed(row.s.coverage_fraction, 2));
  return "";
}

}  // namespace

// A start pose 0.7..1.8 m from a random obstacle, facing it, the footprint clear.
std::optional<sim::Scenario> assistedScenario(std::uint64_t seed, std::string& err) {
  auto sc = sim::loadScenario("random:" + std::to_string(seed), err);
  if (!sc) return std::nullopt;
  std::vector<Eigen::Vector2d> targets;
  for (const auto& b : sc->world.boxes) targets.push_back(b.centre);
  for (const auto& c : sc->world.cylinders) targets.push_back(c.centre);
  for (const auto& b : sc->world.balls) targets.push_back(b.centre);
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& w : sc->world.walls) {
    lo = lo.cwiseMin(w.a.cwiseMin(w.b));
    hi = hi.cwiseMax(w.a.cwiseMax(w.b));
  }
  lo += Eigen::Vector2d(0.3, 0.3);
  hi -= Eigen::Vector2d(0.3, 0.3);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int tries = 0; tries < 200 && !targets.empty(); ++tries) {
    const Eigen::Vector2d t = targets[static_cast<size_t>(u(rng) * targets.size()) % targets.size()];
    const double a = 2 * M_PI * u(rng), d = 0.7 + 1.1 * u(rng);
    const Eigen::Vector2d p = t + d * Eigen::Vector2d(std::cos(a), std::sin(a));
    // Inside the room (the walls' bounding box) and with a free run towards
    // the target, so that it is the obstacle the operator drives at.
    if (p.x() < lo.x() || p.y() < lo.y() || p.x() > hi.x() || p.y() > hi.y()) continue;
    bool clear = true;
    for (double s = 0; s <= d - 0.45 && clear; s += 0.05) {
      const Eigen::Vector2d q = p + s * (t - p).normalized();
      clear = footprintClearance_m(sc->world, q.x(), q.y(), sc->robot.radius_m) >= 0.1;
    }
    if (!clear) continue;
    sc->start = {p.x(), p.y(), std::atan2(t.y() - p.y(), t.x() - p.x())};
    sc->name = "assisted:" + std::to_string(seed);
    return sc;
  }
  return sc;  // no obstacle to face: the generator's own start
}

namespace {

std::string tableRows(const std::vector<Row>& rows) {
  std::string t = "| planner | scenario | sim min | collisions | first collision (s) | mean speed (m/s) | coverage | "
                  "stuck (s) | causes | figure |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    t += "| " + r.planner + " | " + r.scenario + " | " + fixed(r.s.sim_minutes, 1) + " | " +
         std::to_string(r.s.collisions) + " | " + (r.s.first_collision_s ? fixed(*r.s.first_collision_s, 1) : "-") +
         " | " + fixed(r.s.mean_speed_mps, 3) + " | " + fixed(r.s.coverage_fraction, 2) + " | " +
         fixed(r.s.stuck_s, 1) + " | " + causesText(r.s) + " | [png](" + r.figure + ") |\n";
  return t;
}


// `flagSlow`: also count the runs that hardly moved (no collision because no
// travel: turning on the spot, creeping), which the collision count hides.
std::string summaryLine(const std::vector<Row>& rows, const char* what, bool flagSlow = false) {
  constexpr double kSlow_mps = 0.05;
  int clean = 0, collisions = 0, slow = 0;
  double speed = 0;
  for (const Row& r : rows) {
    clean += r.s.collisions == 0;
    collisions += r.s.collisions;
    speed += r.s.mean_speed_mps;
    slow += r.s.mean_speed_mps < kSlow_mps;
  }
  std::string line = std::to_string(clean) + " of " + std::to_string(rows.size()) + " " + what +
                     " without a collision (" + std::to_string(collisions) + " collisions in all), mean speed " +
                     fixed(rows.empty() ? 0.0 : speed / rows.size(), 3) + " m/s.";
  if (flagSlow && slow > 0)
    line += " The robot averaged under " + fixed(kSlow_mps, 2) + " m/s in " + std::to_string(slow) + " of " +
            std::to_string(rows.size()) + " (it turned on the spot or crept: floors of two colours in large "
            "patches, one taken for obstacle all round).";
  return line + "\n";
}

std::string writeClosedLoopMarkdown(const ClosedLoopReportSpec& spec, const std::vector<Row>& matrix,
                                    const std::vector<Row>& random, const std::vector<Row>& assisted,
                                    const std::string& outDir) {
  std::ostringstream md;
  md << "# Closed-loop evaluation\n\n"
     << "Generated by `sightline-cli run-report`: the whole loop (simulated camera " << spec.width << "x"
     << spec.height << " -> perception -> planner -> arbiter -> direct link -> simulated robot) headless in "
     << "simulated time, seed " << spec.seed << ". Scored from the simulator's ground truth "
     << "(core/include/sightline/eval/closed_loop.hpp defines every metric); a collision is a contact event, "
     << "classified as *planner* (the map held the obstacle), *perception miss* (in the camera's view in the "
     << "last 3 s, not in the map) or *out of view*.\n\n"
     << "**Durations of this edition:** " << fixed(spec.minutes, 2) << " simulated minutes per planner x scenario run, "
     << spec.randomCount << " random scenarios x " << fixed(spec.randomMinutes, 2) << " min, " << spec.assistedRuns
     << " assisted runs x " << fixed(spec.assistedSeconds, 0) << " s. Issue 10 asks for 60 min per built-in, "
     << "50 random x 5 min and 100 assisted runs: `sightline-cli run-report --out docs --minutes 60 "
     << "--random 50 --random-minutes 5 --assisted 100` (hours of machine time).\n\n"
     << "## The seeds' closed-loop figures\n\n"
     << "- Clarke's i-Rat (003 sec. 9): first collision after 7 min 13 s, mean speed 31 mm/s.\n"
     << "- Bonin-Font & Ortiz (004): four scenes traversed at 40 mm/s.\n"
     << "- Li et al. (001): waypoint paths with < 5 % position error on a Pioneer 3-DX (not a collision figure; "
     << "our runs report collisions and coverage instead).\n\n"
     << "## Speed and the camera's view\n\n"
     << "Every planner's wish passes the governor, which bounds forward speed by v tau + v^2 / 2a <= room "
     << "(tau = `planner.latency_s`, 0.1 s: frame, control period, processing; a = `planner.decel_mps2`, "
     << "0.8 m/s^2, below the robot's 1 m/s^2), once with room = the footprint's free travel to the first obstacle "
     << "the map holds less the stop clearance, and once with room = the floor the map holds as seen free "
     << "along the path less the footprint with its margin (0.16 m), so that it never drives fast into what the "
     << "camera has not looked at. The default camera (0.20 m high, 22 deg pitch) sees the floor from 0.25 m "
     << "ahead of the robot's centre, 0.09 m beyond footprint and margin: an obstacle first appearing at the "
     << "bottom edge of the image can be stopped for up to 0.31 m/s. At the 0.5 m/s cruise the loop needs "
     << "0.05 + 0.16 = 0.21 m to stop, so a static obstacle must be in the map 0.37 m from the centre, 0.12 m "
     << "inside the view (floor contacts reach 3 m).\n\n"
     << "## Planner x scenario\n\n" << summaryLine(matrix, "runs") << "\n" << tableRows(matrix)
     << "\n## Random clutter (default planner)\n\n" << summaryLine(random, "random scenarios", true) << "\n"
     << tableRows(random)
     << "\n## Assisted mode: an operator holding forward\n\n"
     << "Each run starts 0.7-1.8 m from a random obstacle of a random:SEED room, facing it; the operator "
     << "holds 0.3 m/s forward for the whole run in assisted mode.\n\n"
     << summaryLine(assisted, "assisted runs") << "\n" << tableRows(assisted);
  const fs::path path = fs::path(outDir) / "closed_loop.md";
  std::ofstream f(path);
  if (!(f << md.str())) return "cannot write '" + path.string() + "'";
  return "";
}

}  // namespace

std::string writeClosedLoopReport(const ClosedLoopReportSpec& specIn, const std::string& outDir) {
  ClosedLoopReportSpec spec = specIn;
  if (spec.planners.empty())
    for (const auto& p : plannerRegistry()) spec.planners.push_back(p.name);
  if (spec.scenarios.empty()) spec.scenarios = sim::closedLoopScenarioNames();
  std::error_code ec;
  fs::create_directories(fs::path(outDir) / "figures" / "closed_loop", ec);
  if (ec) return "cannot create '" + outDir + "/figures/closed_loop': " + ec.message();
  std::vector<Row> matrix, random, assisted;
  for (const auto& p : spec.planners)
    for (const auto& sc : spec.scenarios) {
      ClosedLoopRunSpec r;
      r.session.scenario = sc;
      r.session.assignments = {"planner.kind=" + p};
      r.minutes = spec.minutes;
      Row row;
      if (auto e = runOne(spec, r, p + "_" + sc, outDir, row); !e.empty()) return e;
      matrix.push_back(row);
    }
  for (int i = 0; i < spec.randomCount; ++i) {
    ClosedLoopRunSpec r;
    r.session.scenario = "random:" + std::to_string(i + 1);
    r.minutes = spec.randomMinutes;
    Row row;
    if (auto e = runOne(spec, r, "random_" + std::to_string(i + 1), outDir, row); !e.empty()) return e;
    random.push_back(row);
  }
  for (int i = 0; i < spec.assistedRuns; ++i) {
    std::string err;
    const auto sc = assistedScenario(kAssistedFirstSeed + static_cast<std::uint64_t>(i), err);
    if (!sc) return err;
    const fs::path file = fs::temp_directory_path() / ("sightline_assisted_" + std::to_string(i) + ".json");
    std::ofstream(file) << sim::scenarioToJson(*sc);
    ClosedLoopRunSpec r;
    r.session.scenario = file.string();
    r.minutes = spec.assistedSeconds / 60.0;
    r.mode = DriveMode::Assisted;
    r.operatorInput = [](double) { return Twist{0.3, 0.0}; };  // the operator holds "forward"
    Row row;
    const std::string e = runOne(spec, r, "assisted_" + std::to_string(i), outDir, row);
    fs::remove(file, ec);
    if (!e.empty()) return e;
    assisted.push_back(row);
  }
  return writeClosedLoopMarkdown(spec, matrix, random, assisted, outDir);
}

}  // namespace sightline::eval
