// sightline-cli four-spot: Li et al.'s Tables 1 and 2 (seed 001) reproduced in
// the simulator — four-spot MIBDM ranging and the ceiling camera, with the
// paper's error metrics (eqs 23, 24) beside the paper's figures.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "cli_util.hpp"
#include "command.hpp"
#include "four_spot_cmds.hpp"
#include "sightline/eval/li_four_spot.hpp"

namespace sightline::cli {
namespace {

int writeScenarios(const std::string& dir) {
  if (const std::string e = makeDirs(dir); !e.empty()) return fail("four-spot", e);
  for (const auto& s : {eval::liRigScenario(), eval::liCeilingScenario()}) {
    const std::string path = dir + "/" + s.name + ".json";
    if (const std::string e = writeFileAtomic(path, sim::scenarioToJson(s)); !e.empty()) return fail("four-spot", e);
    std::printf("wrote %s\n", path.c_str());
  }
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{"Li et al.'s four-spot ranging and ceiling camera (seed 001 Tables 1, 2) in the simulator", "four-spot"};
  std::string table = "both", rigFile, ceilingFile, writeDir, spotsIn, spotsOut;
  double drift = 0;
  app.add_option("--table", table, "which table: 1 (ceiling camera), 2 (robot with laser rig) or both")
      ->check(CLI::IsMember({"1", "2", "both"}));
  app.add_option("--rig-scenario", rigFile, "scenario with a laser_rig (default: the built-in li_rig set-up)");
  app.add_option("--ceiling-scenario", ceilingFile, "scenario with an overhead_camera (default: li_ceiling)");
  app.add_option("--pitch-drift", drift, "Table 2: the camera tilts by DEG after the lines were built (vibration)")
      ->check(CLI::Range(-10.0, 10.0));
  app.add_option("--spots", spotsIn, "Table 2: build the lines from the spots in this four-spot file, not the finder's");
  app.add_option("--write-spots", spotsOut, "Table 2: write the spots used to this four-spot file (process --four-spot)");
  app.add_option("--write-scenarios", writeDir, "write the two default set-ups as scenario JSON into DIR and stop");
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  if (!writeDir.empty()) return writeScenarios(writeDir);
  std::string err;
  int rc = 0;
  if (table != "1") {
    auto s = rigFile.empty() ? std::optional(eval::liRigScenario()) : loadScenario(rigFile, err);
    if (!s) return fail("four-spot", err);
    if (const int r2 = table2(*s, drift, spotsIn, spotsOut); r2 == 1) return 1;
    else rc |= r2;
  }
  if (table != "2") {
    auto s = ceilingFile.empty() ? std::optional(eval::liCeilingScenario()) : loadScenario(ceilingFile, err);
    if (!s) return fail("four-spot", err);
    if (const int r1 = table1(*s); r1 == 1) return 1;
    else rc |= r1;
  }
  return rc;
}

Register reg({"four-spot", "Li's four-spot laser ranging and ceiling camera (seed 001 Tables 1, 2) in the simulator", run});

}  // namespace
}  // namespace sightline::cli
