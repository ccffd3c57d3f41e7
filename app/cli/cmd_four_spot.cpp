// sightline-cli four-spot: Li et al.'s Tables 1 and 2 (seed 001) reproduced in
// the simulator — four-spot MIBDM ranging and the ceiling camera, with the
// paper's error metrics (eqs 23, 24) beside the paper's figures.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/eval/li_four_spot.hpp"

namespace sightline::cli {
namespace {

std::string cm(const std::optional<Eigen::Vector2d>& p) {
  if (!p) return "-";
  char b[48];
  std::snprintf(b, sizeof b, "(%.1f, %.1f)", p->x(), p->y());
  return b;
}

// Prints the rows; returns the largest eq-24 error (percent) inside the visual domain.
double printRows(const std::vector<eval::LiRow>& rows, bool paper, bool eq7) {
  std::printf("%-9s %-16s %-18s %7s %-18s %7s %7s %s%s\n", "point", "truth cm", paper ? "paper cm" : "", paper ? "paper%" : "",
              "measured cm", "eq23cm", "eq24%", eq7 ? "eq7-as-printed% " : "", "domain");
  double worst = 0;
  for (const auto& r : rows) {
    char paperCol[64] = "", pct[16] = "", eq7col[24] = "";
    if (paper) std::snprintf(paperCol, sizeof paperCol, "(%.1f, %.1f)", r.paper_cm.x(), r.paper_cm.y());
    if (paper) std::snprintf(pct, sizeof pct, "%.2f", r.paperErr_pct);
    if (eq7) std::snprintf(eq7col, sizeof eq7col, "%-16.2f ", r.eq7_pct);
    std::printf("%-9s %-16s %-18s %7s %-18s %7.2f %7.2f %s%s%s\n", r.label.c_str(), cm(r.truth_cm).c_str(), paperCol, pct,
                cm(r.ours_cm).c_str(), r.err_cm, r.err_pct, eq7col, r.inVisualDomain ? "in" : "out",
                r.error.empty() ? "" : ("  " + r.error).c_str());
    if (r.inVisualDomain) worst = std::max(worst, std::isnan(r.err_pct) ? 1e9 : r.err_pct);
  }
  return worst;
}

int run(int argc, char** argv) {
  CLI::App app{"Li et al.'s four-spot ranging and ceiling camera (seed 001 Tables 1, 2) in the simulator", "four-spot"};
  std::string table = "both", rigFile, ceilingFile, writeDir;
  double drift = 0;
  app.add_option("--table", table, "which table: 1 (ceiling camera), 2 (robot with laser rig) or both")
      ->check(CLI::IsMember({"1", "2", "both"}));
  app.add_option("--rig-scenario", rigFile, "scenario with a laser_rig (default: the built-in li_rig set-up)");
  app.add_option("--ceiling-scenario", ceilingFile, "scenario with an overhead_camera (default: li_ceiling)");
  app.add_option("--pitch-drift", drift, "Table 2: the camera tilts by DEG after the lines were built (vibration)")
      ->check(CLI::Range(-10.0, 10.0));
  app.add_option("--write-scenarios", writeDir, "write the two default set-ups as scenario JSON into DIR and stop");
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  if (!writeDir.empty()) {
    if (const std::string e = makeDirs(writeDir); !e.empty()) return fail("four-spot", e);
    for (const auto& s : {eval::liRigScenario(), eval::liCeilingScenario()}) {
      const std::string path = writeDir + "/" + s.name + ".json";
      FILE* f = std::fopen(path.c_str(), "w");
      if (!f) return fail("four-spot", "cannot write " + path);
      const std::string js = sim::scenarioToJson(s);
      std::fwrite(js.data(), 1, js.size(), f);
      std::fclose(f);
      std::printf("wrote %s\n", path.c_str());
    }
    return 0;
  }
  std::string err;
  int rc = 0;
  if (table != "1") {
    auto s = rigFile.empty() ? std::optional(eval::liRigScenario()) : loadScenario(rigFile, err);
    if (!s) return fail("four-spot", err);
    const eval::LiRigRun r = eval::runLiTable2(*s, drift);
    if (!r.error.empty()) return fail("four-spot", r.error);
    std::printf("Table 2 (robot webcam + four laser spots), scenario %s\n", s->name.c_str());
    for (int i = 0; i < 4; ++i)
      std::printf("  spot Ls%d at (%.2f, %.2f) px, projected beam hit (%.2f, %.2f) px\n", i + 1, r.spots.spots->px[i].x(),
                  r.spots.spots->px[i].y(), r.spotTruth[i].x(), r.spotTruth[i].y());
    std::printf("  pitch from the lines' vanishing point %.2f deg (mount %.2f), lines' heading %.2f deg; drift %.2f deg\n",
                r.pitchSpots_deg, r.pitchTrue_deg, r.yawSpots_deg, drift);
    const double worst = printRows(r.rows, true, true);
    std::printf("largest eq-24 error inside the visual domain: %.2f %% (paper: most under 5 %%)\n\n", worst);
    rc |= worst < 5.0 ? 0 : 2;
  }
  if (table != "2") {
    auto s = ceilingFile.empty() ? std::optional(eval::liCeilingScenario()) : loadScenario(ceilingFile, err);
    if (!s) return fail("four-spot", err);
    const eval::LiCeilingRun r = eval::runLiTable1(*s);
    if (!r.error.empty()) return fail("four-spot", r.error);
    std::printf("Table 1 (ceiling webcam), scenario %s; arena X along the view, Y from the left wall\n", s->name.c_str());
    printRows(r.rows, true, false);
    std::printf("robot marker fixes:\n");
    printRows(r.robot, false, false);
    double worstCm = 0;
    for (const auto& f : r.robot)
      worstCm = std::max(worstCm, f.ours_cm ? (*f.ours_cm - f.truth_cm).norm() : 1e9);
    std::printf("largest robot position error: %.2f cm (target: 2 cm)\n", worstCm);
    rc |= worstCm <= 2.0 ? 0 : 2;
  }
  return rc;
}

Register reg({"four-spot", "Li's four-spot laser ranging and ceiling camera (seed 001 Tables 1, 2) in the simulator", run});

}  // namespace
}  // namespace sightline::cli
