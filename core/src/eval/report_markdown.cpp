// The report's Markdown step: the fixed text comes from the embedded template
// (resources/report/evaluation.md.tpl); this file computes what fills it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "report_steps.hpp"
#include "sightline/eval/report_template.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::report_detail {

std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

namespace {

const std::vector<std::string> kMainScenarios{"corridor", "office", "arena"};

bool isHardCase(const std::string& s) {
  return std::find(kMainScenarios.begin(), kMainScenarios.end(), s) == kMainScenarios.end();
}

const ScoreRow* bestSingle(const std::vector<ScoreRow>& rows) {
  const ScoreRow* best = nullptr;
  for (const auto& r : rows)
    if (r.single && std::isfinite(meanIoU(r.counts)) && (!best || meanIoU(r.counts) > meanIoU(best->counts)))
      best = &r;
  return best;
}

const ScoreRow* byName(const std::vector<ScoreRow>& rows, const std::string& name) {
  for (const auto& r : rows)
    if (r.config == name) return &r;
  return nullptr;
}

std::vector<ScoreRow> rowsOf(const std::vector<ScoreRow>& rows, const std::string& dataset) {
  std::vector<ScoreRow> out;
  for (const auto& r : rows)
    if (r.dataset == dataset) out.push_back(r);
  return out;
}

std::string headlineRow(const std::string& data, const ScoreRow* r, const std::string& tag) {
  if (!r) return "";
  const EvalSummary& s = r->summary;
  return "| " + data + " | " + tag + r->config + " | " + fmt("%.3f", s.floorIoU) + " | " +
         fmt("%.3f", obstacleIoU(r->counts)) + " | " + fmt("%.1f %%", 100 * s.obstacleCalledFloorRate) + " | " +
         fmt("%.1f cm", 100 * s.medianAbs_m) + " | " + fmt("%.1f %%", 100 * s.medianRel) + " | " +
         fmt("%.1f cm", 100 * s.p90Abs_m) + " |\n";
}

// A sentence ranking the configs of one dataset.
std::string rankingSentence(const std::vector<ScoreRow>& rows) {
  const ScoreRow *bestIoU = nullptr, *worstIoU = nullptr, *safest = nullptr, *leastSafe = nullptr;
  for (const auto& r : rows) {
    const auto& s = r.summary;
    const double m = meanIoU(r.counts);
    if (std::isfinite(m)) {
      if (!bestIoU || m > meanIoU(bestIoU->counts)) bestIoU = &r;
      if (!worstIoU || m < meanIoU(worstIoU->counts)) worstIoU = &r;
    }
    if (std::isfinite(s.obstacleCalledFloorRate)) {
      if (!safest || s.obstacleCalledFloorRate < safest->summary.obstacleCalledFloorRate) safest = &r;
      if (!leastSafe || s.obstacleCalledFloorRate > leastSafe->summary.obstacleCalledFloorRate) leastSafe = &r;
    }
  }
  std::ostringstream o;
  if (bestIoU && worstIoU)
    o << "Best mean IoU (floor, obstacle): **" << bestIoU->config << "** (" << fmt("%.3f", meanIoU(bestIoU->counts))
      << "), worst: **" << worstIoU->config << "** (" << fmt("%.3f", meanIoU(worstIoU->counts)) << "). ";
  if (safest && leastSafe)
    o << "Fewest obstacle pixels called floor: **" << safest->config << "** ("
      << fmt("%.1f %%", 100 * safest->summary.obstacleCalledFloorRate) << "), most: **" << leastSafe->config << "** ("
      << fmt("%.1f %%", 100 * leastSafe->summary.obstacleCalledFloorRate) << ").";
  return o.str();
}

std::string headerSection(const ReportOptions& opt, const ReportData& data) {
  std::string configs;
  for (const auto& c : data.configs)
    configs += fillPiece("configuration", {{"name", c.name}, {"description", c.description}});
  return fillPiece("header", {{"command", opt.command.empty() ? "sightline-cli report --out docs" : opt.command},
                              {"frames", std::to_string(opt.frames)},
                              {"configurations", configs}});
}

// Pooling weighs by pixels: how much of the obstacle count one scene holds.
std::string poolingNote(const ReportResult& res) {
  long long all = 0, most = 0;
  std::string mostName;
  for (const auto& r : res.sim)
    if (r.config == kFusedDefaultConfig) {
      all += r.counts.gtObstacle;
      if (r.counts.gtObstacle > most) {
        most = r.counts.gtObstacle;
        mostName = r.dataset;
      }
    }
  if (all <= 0) return {};
  return fillPiece("headline_pooling", {{"share", fmt("%.0f %%", 100.0 * most / all)}, {"scene", mostName}});
}

std::string headlineSection(const ReportOptions& opt, const ReportResult& res, const ReportData& data) {
  const std::string sim = reportNote("headline_sim_data"), real = reportNote("headline_real_data");
  const std::string simData = fillTemplate(sim, {{"count", std::to_string(data.scenarios.size())}});
  std::string rows = headlineRow(simData, byName(res.simTotal, kFusedDefaultConfig), "") +
                     headlineRow(simData, bestSingle(res.simTotal), "best single: ");
  if (!data.real.empty())
    rows += headlineRow(real, byName(res.realTotal, kFusedDefaultConfig), "") +
            headlineRow(real, bestSingle(res.realTotal), "best single: ");
  std::string ranging;
  if (opt.ranging) {
    std::string methods;
    for (size_t m = 0; m < res.ranging.methods.size(); ++m)
      methods += (m ? ", " : "") + res.ranging.methods[m] + " " +
                 fmt("%.1f %%", 100 * res.ranging.overallMeanRelError(m));
    ranging = fillPiece("headline_ranging", {{"methods", methods}});
  }
  return fillPiece("headline", {{"rows", rows},
                                {"ranging", ranging},
                                {"pooling", poolingNote(res)},
                                {"pooled_table", formatScoreTable(res.simTotal, false)}});
}

// Each configuration's worst scenarios by each kind of error.
std::string failureLine(const ReportResult& res, const DetectorConfig& c) {
  const ScoreRow *miss = nullptr, *alarm = nullptr;
  for (const auto& r : res.sim) {
    if (r.config != c.name) continue;
    const auto& su = r.summary;
    if (std::isfinite(su.obstacleCalledFloorRate) &&
        (!miss || su.obstacleCalledFloorRate > miss->summary.obstacleCalledFloorRate))
      miss = &r;
    if (std::isfinite(su.floorCalledObstacleRate) &&
        (!alarm || su.floorCalledObstacleRate > alarm->summary.floorCalledObstacleRate))
      alarm = &r;
  }
  std::ostringstream o;
  const ScoreRow* tot = byName(res.simTotal, c.name);
  o << "- **" << c.name << "**";
  if (tot) o << " (pooled mean IoU " << fmt("%.3f", meanIoU(tot->counts)) << ")";
  o << ". ";
  const std::string note = reportNote("detector." + c.name);
  if (!note.empty()) o << note << " ";
  if (miss)
    o << "Most obstacle pixels called floor: *" << miss->dataset << "* ("
      << fmt("%.1f %%", 100 * miss->summary.obstacleCalledFloorRate) << ")";
  if (alarm)
    o << "; most floor called obstacle: *" << alarm->dataset << "* ("
      << fmt("%.1f %%", 100 * alarm->summary.floorCalledObstacleRate) << ")";
  o << ".\n";
  return o.str();
}

std::string scenarioSections(const ReportResult& res, const ReportData& data) {
  std::string lines;
  for (const auto& c : data.configs) lines += failureLine(res, c);
  std::string out = fillPiece("failures", {{"detectors", lines}});
  for (const auto& name : data.scenarios) {
    const std::vector<ScoreRow> rows = rowsOf(res.sim, name);
    const std::string note = reportNote("hard_case." + name);
    const auto fig = data.simFigures.find(name);
    const auto desc = data.scenarioDescription.find(name);
    out += fillPiece(
        "scenario",
        {{"name", name},
         {"hard_case", isHardCase(name) ? " (hard case)" : ""},
         {"description", desc == data.scenarioDescription.end() ? "" : desc->second},
         {"table", formatScoreTable(rows, false)},
         {"ranking", rankingSentence(rows)},
         {"why", note.empty() ? "" : fillPiece("scenario_why", {{"note", note}})},
         {"figure", fig == data.simFigures.end() || fig->second.empty()
                        ? ""
                        : fillPiece("scenario_figure", {{"name", name}, {"path", fig->second}})}});
  }
  return out;
}

std::string realSection(const ReportResult& res, const ReportData& data) {
  if (data.real.empty()) return reportPiece("real_missing");
  std::string planes;
  for (const auto& rf : data.real) planes += rf.planeRow;
  std::string out = fillPiece("real", {{"planes", planes}, {"pooled_table", formatScoreTable(res.realTotal, false)}});
  for (const auto& rf : data.real) {
    const std::vector<ScoreRow> rows = rowsOf(res.real, rf.name);
    if (rows.empty()) continue;
    const std::string figure =
        rf.figure.empty() ? "" : fillPiece("real_figure", {{"name", rf.name}, {"path", rf.figure}});
    out += fillPiece("real_frame", {{"name", rf.name},
                                    {"origin", rf.origin},
                                    {"table", formatScoreTable(rows, false)},
                                    {"ranking", rankingSentence(rows)},
                                    {"figure", figure}});
  }
  return out;
}

std::string realExtraSection(const ReportResult& res, const ReportData& data) {
  std::string out;
  for (const auto& e : data.realExtra) {
    const std::vector<ScoreRow> rows = rowsOf(res.realExtra, e.name);
    if (rows.empty()) continue;
    const std::string piece = e.name == "gmrpd-corridor" ? "real_gmrpd" : "real_sequence";
    out += fillPiece(piece, {{"note", e.note},
                             {"table", formatScoreTable(rows, false)},
                             {"ranking", rankingSentence(rows)},
                             {"figure", e.figure.empty() ? "" : fillPiece("real_extra_figure", {{"name", e.name}, {"path", e.figure}})}});
  }
  return out;
}

// Mean error per distance and method, with a mean row.
std::string rangingErrorTable(const RangingResult& rr) {
  std::ostringstream md;
  md << "| actual (mm) |";
  for (const auto& name : rr.methods) md << " " << name << " err |";
  md << "\n|---:|";
  for (size_t i = 0; i < rr.methods.size(); ++i) md << "---:|";
  md << "\n";
  for (size_t d = 0; d < rr.distances_m.size(); ++d) {
    md << "| " << fmt("%.0f", rr.distances_m[d] * 1000) << " |";
    for (size_t mi = 0; mi < rr.methods.size(); ++mi) {
      md << " " << fmt("%.1f %%", 100 * rr.meanRelError[mi][d]);
      if (rr.missed[mi][d]) md << " (" << rr.missed[mi][d] << " missed)";
      md << " |";
    }
    md << "\n";
  }
  md << "| **mean** |";
  for (size_t mi = 0; mi < rr.methods.size(); ++mi)
    md << " **" << fmt("%.1f %%", 100 * rr.overallMeanRelError(mi)) << "** |";
  md << "\n";
  return md.str();
}

// Perceived distance per ball of one method.
std::string perBallTable(const RangingResult& rr, size_t mi) {
  std::ostringstream md;
  md << "| actual (mm) |";
  for (double b : rr.bearings_deg) md << " " << fmt("%+.0f°", b) << " |";
  md << "\n|---:|";
  for (size_t b = 0; b < rr.bearings_deg.size(); ++b) md << "---:|";
  md << "\n";
  for (size_t d = 0; d < rr.distances_m.size(); ++d) {
    md << "| " << fmt("%.0f", rr.distances_m[d] * 1000) << " |";
    for (double v : rr.perceived_m[mi][d]) md << " " << fmt("%.0f", v * 1000) << " |";
    md << "\n";
  }
  return md.str();
}

std::string rangingSection(const ReportResult& res, const ReportData& data) {
  const RangingResult& rr = res.ranging;
  const sim::Scenario rs = sim::rangingScenario(0.3);
  const Mount& m = rs.camera.mount;
  std::string out = fillPiece(
      "ranging",
      {{"radius", fmt("%.0f mm", rs.world.balls.empty() ? 0 : rs.world.balls[0].radius_m * 1000)},
       {"height", fmt("%.2f m", m.height_m)},
       {"pitch", fmt("%.0f°", m.pitch_deg)},
       {"fov", fmt("%.0f°", 2 * std::atan(rs.camera.width / (2 * rs.camera.fx)) * 180 / M_PI)},
       {"ahead", fmt("%.2f m", m.x_m)},
       {"frames", std::to_string(rr.framesPerPosition)},
       {"figure", data.rangingFigure.empty() ? "" : fillPiece("ranging_figure", {{"path", data.rangingFigure}})},
       {"table", rangingErrorTable(rr)}});
  for (size_t mi = 0; mi < rr.methods.size(); ++mi)
    out += fillPiece("ranging_details", {{"method", rr.methods[mi]}, {"table", perBallTable(rr, mi)}});
  return out;
}

// Li et al.'s eqs 23, 24 per configuration, pooled over the simulator scenarios.
std::string liMetricsSection(const ReportResult& res) {
  std::string rows;
  for (const auto& r : res.simTotal) {
    const EvalSummary& s = r.summary;
    rows += fillPiece("li_metrics_row", {{"config", r.config},
                                         {"contacts", std::to_string(s.contacts)},
                                         {"e23", fmt("%.1f cm", s.liEq23Median_cm)},
                                         {"e23p90", fmt("%.1f cm", s.liEq23P90_cm)},
                                         {"e24", fmt("%.1f %%", 100 * s.liEq24Median)},
                                         {"e24p90", fmt("%.1f %%", 100 * s.liEq24P90)},
                                         {"under5", fmt("%.0f %%", 100 * s.liEq24Under5)}});
  }
  return rows.empty() ? "" : fillPiece("li_metrics", {{"rows", rows}});
}

}  // namespace

std::string reportMarkdown(const ReportOptions& opt, const ReportResult& res, const ReportData& data) {
  std::string md = headerSection(opt, data) + headlineSection(opt, res, data) + scenarioSections(res, data) +
                   realSection(res, data) + realExtraSection(res, data) + liMetricsSection(res);
  if (opt.ranging) md += rangingSection(res, data);
  if (!res.warnings.empty()) {
    std::string w;
    for (const auto& s : res.warnings) w += "- " + s + "\n";
    md += fillPiece("warnings", {{"warnings", w}});
  }
  return md + fillPiece("footer", {{"elapsed", fmt("%.0f s", res.elapsed_s)}});
}

}  // namespace sightline::report_detail
