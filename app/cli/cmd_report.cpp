// sightline-cli report: the evaluation report (docs/evaluation.md and its figures).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/eval/report.hpp"

namespace sightline::cli {
namespace {

int run(int argc, char** argv) {
  CLI::App app{"Evaluate every detector alone and fused on the simulator scenarios, the real RGB-D frames "
               "(depth-derived labels) and Clarke's ranging experiment; write OUT/evaluation.md and OUT/eval/*.png",
               "report"};
  ReportOptions opt;
  std::string realData = "../shared/data/real";
  bool noRanging = false, noReal = false;
  app.add_option("--out", opt.outDir, "output folder (evaluation.md and eval/ go here)")->required();
  app.add_option("--frames", opt.frames, "rendered frames per scenario")->check(CLI::Range(1, 1000));
  app.add_option("--real-data", realData,
                 "folder of the real RGB-D frames (with rgbd-frames/); default ../shared/data/real, skipped if absent");
  app.add_option("--scenario", opt.scenarios, "only these scenarios (repeatable; default: every built-in one)");
  app.add_option("--config", opt.configs, "only these detector configurations (repeatable; default: all)");
  app.add_option("--ranging-frames", opt.rangingFrames, "frames averaged per ranging position")
      ->check(CLI::Range(1, 50));
  app.add_option("--set", opt.sets, "key=value for every configuration (repeatable; e.g. a changed default)");
  app.add_flag("--no-ranging", noRanging, "skip Clarke's ranging experiment");
  app.add_flag("--no-real", noReal, "skip the real RGB-D frames");
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  opt.ranging = !noRanging;
  std::error_code ec;
  const bool realGiven = app.count("--real-data") > 0;
  if (!noReal) {
    if (std::filesystem::is_directory(realData, ec)) {
      opt.realDataDir = realData;
    } else if (realGiven) {
      return fail("report", "--real-data '" + realData + "' is not a folder");
    } else {
      std::fprintf(stderr, "sightline-cli report: note: no real frames at '%s' (run from the repository root, or "
                           "pass --real-data DIR); skipping them\n", realData.c_str());
    }
  }
  // The command as given, so the report says how to regenerate it.
  std::string cmd = "sightline-cli report";
  for (int i = 1; i < argc; ++i) cmd += std::string(" ") + argv[i];
  opt.command = cmd;

  std::unique_ptr<Progress> bar;
  std::string stage;
  opt.progress = [&](const std::string& s, int done, int total) {
    if (s != stage) {
      if (bar) bar->finish();
      if (!stage.empty() && bar) std::fprintf(stderr, "done: %s\n", stage.c_str());
      stage = s;
      bar = std::make_unique<Progress>(s, total);
    }
    bar->update(done);
  };
  const ReportResult r = generateReport(opt);
  if (bar) bar->finish();
  for (const auto& w : r.warnings) std::fprintf(stderr, "sightline-cli report: warning: %s\n", w.c_str());
  if (!r.error.empty()) return fail("report", r.error);
  std::printf("wrote %s and %zu figures in %.0f s\n", r.markdownPath.c_str(), r.figures.size(), r.elapsed_s);
  return 0;
}

Register reg({"report", "evaluate all detectors (simulator, real frames, ranging) into a Markdown report", run});

}  // namespace
}  // namespace sightline::cli
