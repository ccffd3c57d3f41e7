#pragma once
// A check of the colour detector's safe region itself (issue 8): Clarke's
// run-time learning assumes the bottom of the image is floor. When a wall or
// a box stands so close that it fills that band, the band is learned as
// floor, and every frame after it calls the real floor obstacle. What gives
// such a scene away in one frame is its top: a straight step edge (the
// object's top against what lies beyond) across most of the image's width,
// near the band. Grout lines and tape are ridges (the same surface on both
// sides), not steps: lines thinner than 14 pixels are removed (ridgeFreeHalf)
// before the steps are measured.
#include <vector>

#include <opencv2/core.hpp>

namespace sightline::detail {

struct SafeRegionLine {
  bool found = false;
  double a = 0, b = 0;  // image row of the line at column u: a + b u
  double coverage = 0;  // fraction of the searched columns on the line
  int rowAt(int u) const { return static_cast<int>(a + b * u + 0.5); }
};

struct SafeRegionCheckOptions {
  int searchTop = 0;          // highest row searched (the band's top minus a margin)
  int searchBottom = 0;       // lowest row searched (exclusive)
  double minStep = 20;        // grey-level difference of the rows above and below
  double minCoverage = 0.7;   // fraction of the columns on one straight line
  double maxSlope = 0.12;     // rows per column: the top of what faces the robot, not a side wall's base
};

// The image both checks work on: rows [top, H) of the 8-bit grey image at half
// resolution, with thin dark lines closed and thin bright lines opened away in
// both directions (lines thinner than kRidgeHalf half pixels: grout, tape,
// carpet lines). Returns top, the full-resolution row of its row 0 (even;
// kAboveHorizon rows above the highest horizon row, 0 without one).
constexpr int kRidgeHalf = 7;
constexpr int kAboveHorizon = 16;
int ridgeFreeHalf(const cv::Mat1b& gray, const std::vector<int>& horizonRow, cv::Mat1b& half, cv::Mat1b& tmp);

// The straight step edge across the full-resolution rows [searchTop,
// searchBottom), found on the ridge-free half image (ridgeFreeHalf, its row 0
// at full row `top`), or found = false; the line is in full-resolution
// coordinates. Columns whose horizon (horizonRow, per full column; may be
// empty) lies below searchTop are not searched.
SafeRegionLine findSafeRegionLine(const cv::Mat1b& half, int top, const std::vector<int>& horizonRow,
                                  const SafeRegionCheckOptions& opt, std::vector<int>& sums);

}  // namespace sightline::detail
