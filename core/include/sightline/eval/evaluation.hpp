#pragma once
// Scores predicted obstacle masks and floor contacts against ground truth
// (rendered by the simulator or derived from depth).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/geometry/ground_model.hpp"

namespace sightline {

struct EvalOptions {
  double maskMaxRange_m = 3.0;     // pixels scored: see the floor within this range (below the horizon)
  double contactMaxRange_m = 2.0;  // contacts scored: true contact within this range
};

struct EvalCounts {
  // Pixels in the scored region.
  long long floorInter = 0, floorUnion = 0;
  long long gtObstacle = 0, obstacleCalledFloor = 0;
  long long gtFloor = 0, floorCalledObstacle = 0;
  std::vector<double> rangeAbs_m, rangeRel;  // per matched contact
  // Li et al. (seed 001) eq 24 per matched contact: |m - r| / |r| for the
  // predicted and true floor points (eq 23, |‖m‖ - ‖r‖|, is rangeAbs_m).
  std::vector<double> positionRel;
  long long gtContacts = 0, matchedContacts = 0;
  int frames = 0;
  void add(const EvalCounts& o);
};

struct EvalSummary {
  int frames = 0;
  double floorIoU = 0;
  double obstacleCalledFloorRate = 0;  // the dangerous error
  double floorCalledObstacleRate = 0;
  long long contacts = 0;
  double contactRecall = 0;  // true contacts (within range) that got a predicted contact in the same column
  double medianAbs_m = 0, p90Abs_m = 0, medianRel = 0, p90Rel = 0;
  // Li et al.'s metrics (seed 001 eqs 23, 24): eq 23 in cm (the range error),
  // eq 24 as a fraction, and the share of contacts with eq 24 under 5 % (the
  // paper: "most of the error is under 5 %").
  double liEq23Median_cm = NAN, liEq23P90_cm = NAN, liEq24Median = NAN, liEq24P90 = NAN, liEq24Under5 = NAN;
};

EvalSummary summarize(const EvalCounts& c);

// One frame. `pred`, `gt`: 8U, 255 obstacle, 0 floor. `predRanges`: per column
// the predicted contact range (NaN = none). `scored` (optional, 8U): only
// pixels where it is non-zero count in the mask scores (e.g. where a
// depth-derived label exists); contacts are always taken from `gt`.
EvalCounts evaluateFrame(const cv::Mat& pred, const cv::Mat& gt, const std::vector<double>& predRanges_m,
                         const GroundModel& ground, const EvalOptions& opt,
                         const cv::Mat& scored = cv::Mat());

// Folders as written by `render` (gt: gt_masks/, camera.yaml) and `process`
// (pred: masks/, contacts.csv). Frames are matched by file stem.
EvalSummary evaluateFolders(const std::string& predDir, const std::string& gtDir, const EvalOptions& opt,
                            std::string& error);

std::string summaryToJson(const EvalSummary& s);

}  // namespace sightline
