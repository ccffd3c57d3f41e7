// The colour detector's connected-floor check (issue 8): the floor is one
// surface that reaches the robot. Floor-coloured pixels without a path of
// floor to the safe region are obstacle, at half resolution throughout.
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "sightline/perception/detectors.hpp"
#include "sightline/perception/mask_kernels.hpp"
#include "sightline/perception/segmenter.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kColourCutHeightM{"colour.connected_min_height_m"};
const DoubleParam kFusionMinWidthM{"fusion.min_width_m"};
}  // namespace

// The half-resolution tables of the connected-floor check, from the
// full-resolution ones (see raisedRowTable, minWidthTable): a half pixel
// covers full rows 2v', 2v'+1 and columns 2u', 2u'+1.
void ColourDetector::halfTables(const GroundModel& g, double height_m, double width_m) {
  const int W = g.width(), H = g.height(), W2 = (W + 1) / 2, H2 = (H + 1) / 2;
  const std::vector<float> raised = raisedRowTable(g, height_m);
  const std::vector<float> minWidth = minWidthTable(g, width_m);
  const std::vector<int>& horizon = g.horizonRow();
  horizonHalf_.assign(static_cast<size_t>(W2), H2);
  raisedHalf_.assign(static_cast<size_t>(W2) * H2, NAN);
  for (int u2 = 0; u2 < W2; ++u2) {
    const int u = 2 * u2, uNext = std::min(u + 1, W - 1);
    // A half row sees the floor when both of its full rows do (in both columns).
    horizonHalf_[static_cast<size_t>(u2)] = std::min(H2, (std::max(horizon[u], horizon[uNext]) + 1) / 2);
    for (int v2 = horizonHalf_[static_cast<size_t>(u2)]; v2 < H2; ++v2) {
      // The run's bottom half row stands for its lower full row; "top > need + 0.5"
      // in full rows is "top' > (need + 0.5) / 2" in half rows.
      const float need = raised[static_cast<size_t>(u) * H + std::min(2 * v2 + 1, H - 1)];
      raisedHalf_[static_cast<size_t>(u2) * H2 + v2] = need / 2 - 0.25f;
    }
  }
  minWidthHalf_.assign(static_cast<size_t>(H2), 0.0f);
  for (int v2 = 0; v2 < H2; ++v2) minWidthHalf_[static_cast<size_t>(v2)] = minWidth[std::min(2 * v2 + 1, H - 1)] / 2;
  visibleHalf_ = cv::Mat1b::zeros(H2, W2);
  for (int u2 = 0; u2 < W2; ++u2)
    for (int v2 = horizonHalf_[static_cast<size_t>(u2)]; v2 < H2; ++v2) visibleHalf_(v2, u2) = 255;
}

// The floor reaches the robot: floor pixels (below the horizon) with no
// 4-connected path of floor pixels to the safe region become obstacle. Low and
// narrow obstacle runs (grout, tape, a shadow's edge, a cable: the segmenter's
// filters with colour.connected_min_height_m and the fusion's minimum width) do
// not cut the floor. All of it at half resolution, where a half pixel is
// obstacle when any of its four pixels is (so one-pixel cuts survive).
void ColourDetector::keepConnectedFloor(const DetectorInput& in, Evidence& out) {
  const ParamValues& p = *in.params;
  const int W = out.map.cols, H = out.map.rows;
  const bool filters = in.ground && in.ground->width() == W && in.ground->height() == H;
  const double h = p.get(kColourCutHeightM), w = p.get(kFusionMinWidthM);
  if (filters && (tablesFor_ != in.ground->id() || tableHeight_ != h || tableWidth_ != w)) {
    halfTables(*in.ground, h, w);
    tablesFor_ = in.ground->id();
    tableHeight_ = h;
    tableWidth_ = w;
  }
  // Obstacle (>= 0.5: a capped shadow pixel, 0.5, is a cut — a dark skirting
  // board has the floor's chromaticity), max-pooled 2 x 2; the flat-run filter
  // scans it transposed.
  maxPoolAtLeast2x2(out.map, 0.5f, floorHalf_);
  if (filters && h > 0) {
    transposeMask(floorHalf_, obstacleHalfT_);
    removeFlatRunsMirrored(obstacleHalfT_, horizonHalf_, raisedHalf_, &floorHalf_);
  }
  if (filters && w > 0) removeNarrowRuns(floorHalf_, minWidthHalf_);
  // Close the small gaps of a skirting board or a wall base (corners, far away)
  // for the connectivity: 3 x 3 here is 6 x 6 pixels of the image. Only the
  // fill's passable mask is grown: floor-coloured specks in an obstacle (a
  // door's grain, a box's shaded face) that the growth swallows are still
  // floor that does not reach the safe region.
  thread_local cv::Mat1b passable;  // scratch of this call only
  cv::dilate(floorHalf_, passable, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  cv::bitwise_not(passable, passable);
  cv::bitwise_not(floorHalf_, floorHalf_);
  if (filters) {
    cv::bitwise_and(passable, visibleHalf_, passable);
    cv::bitwise_and(floorHalf_, visibleHalf_, floorHalf_);
  }
  // No floor in the safe region: nothing to anchor on, left as it is.
  if (floodFill4(passable, regionHalf_, regionHalfBox_, reachedHalf_, fillStack_) == 0) return;
  // The floor beside reached floor that the growth took (the rim along every
  // obstacle) is reached too.
  cv::dilate(reachedHalf_, reachedHalf_, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  const int cleared = raiseUnreachedFloor(floorHalf_, reachedHalf_, 0.5f, out.map);
  out.diagnostics["unconnected_floor_px"] = cleared;
}


}  // namespace sightline
