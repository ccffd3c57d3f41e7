#pragma once
// The evaluation report (`sightline-cli report`): every built-in scenario
// rendered with ground truth and scored per detector alone and fused; the real
// RGB-D frames scored against depth-derived labels; Clarke's ranging
// experiment; written as one Markdown file with its figures, so that the
// numbers can be regenerated with one command.
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/params.hpp"
#include "sightline/eval/evaluation.hpp"
#include "sightline/eval/ranging.hpp"

namespace sightline {

// One way of running the perception stage: a detector alone or a fusion.
struct DetectorConfig {
  std::string name;         // "colour", "edge", ..., "fused (default)", "fused (column median)"
  std::string description;  // how it differs from the defaults
  ParamValues params;
  bool single = false;      // one detector alone
};

// Names of the fused configurations and of the ranging experiment's geometric limit.
inline constexpr const char* kFusedDefaultConfig = "fused (default)";
inline constexpr const char* kFusedMedianConfig = "fused (column median)";
// The default fusion with the geometric verification switched the other way
// from the defaults ("geometry.verify"): with it when the default is without,
// and the other way round — so the report always shows the pair.
inline constexpr const char* kFusedGeometryConfig = "fused + geometry";
inline constexpr const char* kFusedAppearanceConfig = "fused, appearance only";
inline constexpr const char* kGroundTruthRangingMethod = "ground-truth mask";

// The configurations the report evaluates — the one place that lists them:
// every detector of the table alone (an "<d>.enabled" key with a matching
// "fusion.w_<d>" weight: that detector on with weight 1, all others off), the
// default fusion, and the column-median fusion of the default detectors.
std::vector<DetectorConfig> reportConfigurations(const ParamTable& table);

// The ranging experiment's methods, taken from `configs`: Clarke's colour and
// edge, the default fusion, and the renderer's label (kGroundTruthRangingMethod).
std::vector<RangingMethod> rangingMethods(const std::vector<DetectorConfig>& configs, const ParamValues& defaults);

struct ScoreRow {
  std::string dataset;  // scenario name or real frame name
  std::string config;
  bool single = false;
  EvalCounts counts;
  EvalSummary summary;
  double medianTotal_ms = 0;  // pipeline time per frame (shared machine; see the benchmarks for speed)
};

// IoU of the obstacle class over the scored pixels (the complement of the
// floor IoU's view: it is not fooled by a detector that calls everything floor).
double obstacleIoU(const EvalCounts& c);
// Mean of the floor and obstacle IoU: how "best single detector" is chosen.
double meanIoU(const EvalCounts& c);

// Markdown table of rows (one row per entry); NaN prints as "–".
std::string formatScoreTable(const std::vector<ScoreRow>& rows, bool withDataset);

// A figure of labelled tiles in a grid (`columns` per row); every tile is
// resized to `tileSize`.
cv::Mat3b tileFigure(const std::vector<std::pair<std::string, cv::Mat>>& tiles, int columns,
                     cv::Size tileSize = {320, 240});
// The input image with obstacle pixels (mask >= 128) tinted red; pixels where
// `unscored` is non-zero are greyed out.
cv::Mat3b maskOverlay(const cv::Mat& bgr, const cv::Mat& obstacleMask, const cv::Mat& unscored = cv::Mat());

struct ReportOptions {
  std::string outDir;                   // writes outDir/evaluation.md and outDir/eval/*.png
  int frames = 20;                      // rendered frames per scenario
  std::vector<std::string> scenarios;   // empty = every built-in scenario except "ranging"
  std::vector<std::string> configs;     // only these configurations (names as reportConfigurations); empty = all
  // key=value assignments applied to every configuration after it is built
  // (evaluate a preset or a changed default on the same data).
  std::vector<std::string> sets;
  std::string realDataDir;              // folder with PROVENANCE.md and rgbd-frames/; empty = skip
  bool ranging = true;
  std::vector<double> rangingDistances_m;  // empty = Clarke's 0.50 .. 0.10 m
  int rangingFrames = 3;                // Clarke averaged three photos per position
  std::string command;                  // the command that regenerates the report (printed in it)
  // Called as work proceeds: stage label, done, total.
  std::function<void(const std::string&, int, int)> progress;
};

struct ReportResult {
  std::string error;  // empty on success
  std::vector<std::string> warnings;
  std::vector<ScoreRow> sim;    // per scenario and config
  std::vector<ScoreRow> real;   // per real frame and config
  std::vector<ScoreRow> realExtra;  // gmrpd-corridor (hand label), nyu-raw-sequence (two-frame): per config
  std::vector<ScoreRow> simTotal, realTotal;  // per config, summed over the datasets
  RangingResult ranging;
  std::string markdownPath;
  std::vector<std::string> figures;
  double elapsed_s = 0;
};

ReportResult generateReport(const ReportOptions& opt);

}  // namespace sightline
