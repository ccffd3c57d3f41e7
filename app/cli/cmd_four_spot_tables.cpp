// sightline-cli four-spot: the two tables' runs and their printing (Li et al.,
// seed 001 Tables 1 and 2, with the paper's error metrics, eqs 23, 24).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cli_util.hpp"
#include "four_spot_cmds.hpp"
#include "sightline/eval/li_four_spot.hpp"
#include "sightline/geometry/four_spot_file.hpp"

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

}  // namespace

// Table 2; 0, 2 (outside Li's 5 %) or 1 (error). `spotsIn` / `spotsOut`: a four-spot file to use / to write.
int table2(const sim::Scenario& s, double drift, const std::string& spotsIn, const std::string& spotsOut) {
  std::string err;
  std::optional<FourSpots> measured;
  if (!spotsIn.empty()) {
    const auto cal = readFourSpotCalibration(spotsIn, err);
    if (!cal) return fail("four-spot", err);
    if (cal->width != s.camera.width || cal->height != s.camera.height)
      return fail("four-spot", spotsIn + ": the spots are for " + std::to_string(cal->width) + "x" +
                                   std::to_string(cal->height) + " images, the scenario camera is " +
                                   std::to_string(s.camera.width) + "x" + std::to_string(s.camera.height));
    measured = cal->spots;
  }
  const eval::LiRigRun r = eval::runLiTable2(s, drift, measured);
  if (!r.error.empty()) return fail("four-spot", r.error);
  std::printf("Table 2 (robot webcam + four laser spots), scenario %s\n", s.name.c_str());
  for (int i = 0; i < 4; ++i)
    std::printf("  spot Ls%d at (%.2f, %.2f) px%s, projected beam hit (%.2f, %.2f) px\n", i + 1,
                r.spots.spots->px[i].x(), r.spots.spots->px[i].y(), r.spotsMeasured ? " (from file)" : "",
                r.spotTruth[i].x(), r.spotTruth[i].y());
  std::printf("  pitch from the lines' vanishing point %.2f deg (mount %.2f), lines' heading %.2f deg; drift %.2f deg\n",
              r.pitchSpots_deg, r.pitchTrue_deg, r.yawSpots_deg, drift);
  const double worst = printRows(r.rows, true, true);
  std::printf("largest eq-24 error inside the visual domain: %.2f %% (paper: most under 5 %%)\n\n", worst);
  if (!spotsOut.empty()) {
    const FourSpotCalibration cal{*r.spots.spots, 0.5 * s.laserRig.spacing_m, s.laserRig.y_m, s.camera.width,
                                  s.camera.height};
    if (err = writeFourSpotCalibration(spotsOut, cal); !err.empty()) return fail("four-spot", err);
    std::printf("wrote %s\n", spotsOut.c_str());
  }
  return worst < 5.0 ? 0 : 2;
}

// Table 1 and the robot fixes; 0, 2 (a fix beyond 2 cm) or 1 (error).
int table1(const sim::Scenario& s) {
  const eval::LiCeilingRun r = eval::runLiTable1(s);
  if (!r.error.empty()) return fail("four-spot", r.error);
  std::printf("Table 1 (ceiling webcam), scenario %s; arena X along the view, Y from the left wall\n", s.name.c_str());
  printRows(r.rows, true, false);
  std::printf("robot marker fixes:\n");
  printRows(r.robot, false, false);
  double worstCm = 0;
  for (const auto& f : r.robot) worstCm = std::max(worstCm, f.ours_cm ? (*f.ours_cm - f.truth_cm).norm() : 1e9);
  std::printf("largest robot position error: %.2f cm (target: 2 cm)\n", worstCm);
  return worstCm <= 2.0 ? 0 : 2;
}

}  // namespace sightline::cli
