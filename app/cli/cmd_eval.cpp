// sightline-cli eval: score `process` output against ground truth.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/eval/evaluation.hpp"

namespace sightline::cli {
namespace {

int run(int argc, char** argv) {
  CLI::App app{"Score predicted masks and contacts (from `process`) against ground truth (from `render`)", "eval"};
  std::string pred, gt;
  EvalOptions opt;
  bool json = false;
  app.add_option("--pred", pred, "folder written by `process` (masks/, contacts.csv)")->required();
  app.add_option("--gt", gt, "folder written by `render` (gt_masks/, camera.yaml)")->required();
  app.add_option("--max-range", opt.maskMaxRange_m, "score pixels that see the floor within this range (m)")
      ->check(CLI::Range(0.1, 100.0));
  app.add_option("--contact-range", opt.contactMaxRange_m, "score contacts whose true range is within this (m)")
      ->check(CLI::Range(0.1, 100.0));
  app.add_flag("--json", json, "print the result as JSON");
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  std::string err;
  const EvalSummary s = evaluateFolders(pred, gt, opt, err);
  if (!err.empty()) return fail("eval", err);
  if (json) {
    std::printf("%s\n", summaryToJson(s).c_str());
    return 0;
  }
  std::printf("frames                       %d\n", s.frames);
  std::printf("floor IoU (<= %.1f m)          %.4f\n", opt.maskMaxRange_m, s.floorIoU);
  std::printf("obstacle called floor        %.4f\n", s.obstacleCalledFloorRate);
  std::printf("floor called obstacle        %.4f\n", s.floorCalledObstacleRate);
  std::printf("contacts scored (<= %.1f m)    %lld (recall %.3f)\n", opt.contactMaxRange_m, s.contacts, s.contactRecall);
  std::printf("range error median / p90     %.4f m / %.4f m\n", s.medianAbs_m, s.p90Abs_m);
  std::printf("relative error median / p90  %.2f %% / %.2f %%\n", 100 * s.medianRel, 100 * s.p90Rel);
  std::printf("Li eq 23 median / p90        %.2f cm / %.2f cm\n", s.liEq23Median_cm, s.liEq23P90_cm);
  std::printf("Li eq 24 median / p90        %.2f %% / %.2f %% (%.1f %% of contacts under 5 %%)\n",
              100 * s.liEq24Median, 100 * s.liEq24P90, 100 * s.liEq24Under5);
  return 0;
}

Register reg({"eval", "score masks and contacts against ground truth (IoU, range error)", run});

}  // namespace
}  // namespace sightline::cli
