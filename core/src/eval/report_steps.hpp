#pragma once
// Internal to the report: what the data steps (report.cpp) hand to the
// Markdown step (report_markdown.cpp) besides the scores in ReportResult.
#include <map>
#include <utility>
#include <string>
#include <vector>

#include "sightline/eval/report.hpp"

namespace sightline::report_detail {

struct RealFrameEntry {
  std::string name, origin;
  std::string planeRow;  // its line of the floor-plane table
  std::string figure;    // relative path, "" if not written
};

// A real data set beyond the RGB-D frames (report_real_extra.cpp): its score
// rows (one per configuration), figure tiles and a sentence of its own figures.
struct RealExtraResult {
  std::string name, note, error;
  std::vector<ScoreRow> rows;
  std::vector<std::pair<std::string, cv::Mat>> tiles;
};
struct RealExtraEntry {
  std::string name, note, figure;  // figure: relative path, "" if not written
};
// gmrpd-corridor: one 1280x720 robot frame scored against its hand label.
RealExtraResult evaluateGmrpd(const std::string& dir, const std::vector<DetectorConfig>& configs,
                              const EvalOptions& eopt);
// nyu-raw-sequence: five frames with camera poses turned into planar odometry;
// frames 2-5 scored against depth-derived labels.
RealExtraResult evaluateNyuSequence(const std::string& dir, const std::vector<DetectorConfig>& configs,
                                    const EvalOptions& eopt);

struct ReportData {
  std::vector<DetectorConfig> configs;
  std::vector<std::string> scenarios;
  std::map<std::string, std::string> scenarioDescription, simFigures;
  std::vector<RealFrameEntry> real;  // frames whose labels could be derived
  std::vector<RealExtraEntry> realExtra;  // gmrpd-corridor, nyu-raw-sequence (rows in ReportResult::realExtra)
  std::string rangingFigure;
};

// The depth-derived label for the true floor contacts: `label` (0 floor, 255
// obstacle, also where depth is missing) with each column's run of pixels
// without depth at the image bottom made floor. A depth camera's field of view
// often misses the colour image's bottom rows (TUM, SUN: the last rows have no
// depth at all); taken as obstacle, every column's true contact would be the
// image bottom. Missing depth elsewhere (a black chair leg) stays obstacle.
// Pixel scores are unaffected: those pixels are not scored.
cv::Mat1b contactLabel(const cv::Mat1b& label, const cv::Mat1b& valid);

// A depth image taken by a depth camera beside the colour camera, seen from the
// colour camera: each depth pixel back-projected with `depthK` (fx, fy, cx, cy),
// moved by the rigid transform p_colour = R p_depth + t, projected with
// `colourK` onto the nearest colour pixel; the nearest point wins where several
// land on one pixel, 0 (missing) where none does. NYU Depth v2's raw frames
// are not registered: the Kinect's depth camera has another focal length
// (583 px against the colour camera's 519 px) and sits 2.5 cm beside it, so a
// pole near the image edge is ~25 px off in the raw depth. Empty on bad input.
struct PinholeK {
  double fx, fy, cx, cy;
};
cv::Mat1f registerDepthToColour(const cv::Mat1f& depth, const PinholeK& depthK, const PinholeK& colourK,
                                const cv::Matx33d& R, const cv::Vec3d& t, const cv::Size& colourSize);
// The Kinect calibration of the NYU Depth v2 toolbox (camera_params.m): the
// colour camera's intrinsics, the depth camera's, and the depth-to-colour transform.
PinholeK nyuColourK();
PinholeK nyuDepthK();
void nyuDepthToColour(cv::Matx33d& R, cv::Vec3d& t);

// Where a mask loses its score against a label (both 8U, >= 128 obstacle): the
// input dimmed, obstacle called floor (the dangerous error) yellow, floor called
// obstacle blue, agreement kept; `unscored` pixels (non-zero) grey as in maskOverlay.
cv::Mat3b errorOverlay(const cv::Mat& bgr, const cv::Mat& pred, const cv::Mat& label, const cv::Mat& unscored);

// "–" for NaN, else printf of `f`.
std::string fmt(const char* f, double v);

// The whole evaluation.md from the results.
std::string reportMarkdown(const ReportOptions& opt, const ReportResult& res, const ReportData& data);

}  // namespace sightline::report_detail
