#pragma once
// Internal to the report: what the data steps (report.cpp) hand to the
// Markdown step (report_markdown.cpp) besides the scores in ReportResult.
#include <map>
#include <string>
#include <vector>

#include "sightline/eval/report.hpp"

namespace sightline::report_detail {

struct RealFrameEntry {
  std::string name, origin;
  std::string planeRow;  // its line of the floor-plane table
  std::string figure;    // relative path, "" if not written
};

struct ReportData {
  std::vector<DetectorConfig> configs;
  std::vector<std::string> scenarios;
  std::map<std::string, std::string> scenarioDescription, simFigures;
  std::vector<RealFrameEntry> real;  // frames whose labels could be derived
  std::string rangingFigure;
};

// "–" for NaN, else printf of `f`.
std::string fmt(const char* f, double v);

// The whole evaluation.md from the results.
std::string reportMarkdown(const ReportOptions& opt, const ReportResult& res, const ReportData& data);

}  // namespace sightline::report_detail
