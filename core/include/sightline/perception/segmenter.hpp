#pragma once
// Runs the enabled detectors, fuses them (Clarke ch. 8: I = sum w_k E_k,
// threshold) and extracts per-column floor contacts.
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sightline/geometry/contact.hpp"
#include "sightline/perception/detector.hpp"

namespace sightline {

struct ColourFloorModel;

struct SegmentationResult {
  std::vector<std::pair<std::string, Evidence>> evidence;  // per enabled detector, in registry order
  cv::Mat1f intensity;     // fused obstacle intensity I in [0,1]
  cv::Mat1b obstacleMask;  // 255 obstacle, 0 floor; above the horizon = obstacle
  std::vector<FloorContact> contacts;  // one per column (hit or max range)
  std::vector<std::pair<std::string, double>> timings_ms;  // stage name -> ms
  std::vector<ObstacleBox> boxes;  // every enabled detector's box overlays, with floor points
  std::vector<WallLine> lines;     // every enabled detector's line overlays (e.g. Li's Hough wall lines)
  // Geometric verification ("geometry.verify"): "ran" 0/1, "pair_status",
  // "promoted_px", "demoted_px", ...; empty when it is off.
  std::map<std::string, double> geometry;
};

class ObstacleSegmenter {
 public:
  ObstacleSegmenter();
  ~ObstacleSegmenter();
  // `frame.image` must have the ground model's size.
  void process(const Frame& frame, const GroundModel& ground, const ParamValues& params,
               SegmentationResult& out);
  void reset();  // forget the previous frame and any learned model
  // The colour detector's starting model (learned offline, e.g. by
  // `sightline-cli learn-floor`); reset() returns to it.
  void setFloorModel(const ColourFloorModel& model);
  // The detectors it runs (when enabled), in registry order.
  std::vector<std::string> detectorNames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The image for a view id: "fused" (or "") the fused obstacle mask (8U), a
// detector's name its evidence (32F); nullptr if that detector did not run.
const cv::Mat* shownEvidence(const SegmentationResult& r, const std::string& view);

// dst = src transposed, for 8-bit masks (16 x 16 SIMD blocks; several times
// faster than cv::transpose on 8U). `dst` must not share `src`'s data.
void transposeMask(const cv::Mat1b& src, cv::Mat1b& dst);

// One horizontal run of filled pixels, x0..x1 inclusive, in row y.
struct FillSpan {
  int y, x0, x1;
};
// Marks in `reached` (255, same size as `passable`) every non-zero pixel of
// `passable` joined by a 4-connected path of non-zero pixels to a pixel that
// is non-zero in both `passable` and `seeds` (seeds looked for inside
// `seedBox` only). Returns the number of pixels reached. The cost grows with
// the area filled, not with the number of components (unlike labelling): each
// run is filled once and its neighbour rows scanned once from it. `stack` is
// scratch kept by the caller.
int floodFill4(const cv::Mat1b& passable, const cv::Mat1b& seeds, const cv::Rect& seedBox, cv::Mat1b& reached,
               std::vector<FillSpan>& stack);

// Obstacles stand up from the floor; floor markings (tile grout, tape, the
// edge of a shadow) lie flat in it. For each column, a run of obstacle pixels
// that starts at floor row b and ends below the row where a point `minHeight_m`
// above b's floor point would appear is flat: it is cleared. Runs that reach
// the horizon are kept. `raisedRow` caches that row per pixel (see
// raisedRowTable). Returns the number of pixels cleared.
int removeFlatRuns(cv::Mat1b& mask, const GroundModel& ground, const std::vector<float>& raisedRow);
// The same on the transposed mask (row u = image column u), which the
// segmenter keeps for the narrow-run filter and the contact scan.
int removeFlatRunsTransposed(cv::Mat1b& maskT, const GroundModel& ground, const std::vector<float>& raisedRow);
// The same for any transposed mask with its own horizon (per column, the first
// row that sees the floor) and table (raisedRowTable's layout) — e.g. at half resolution.
int removeFlatRunsTransposed(cv::Mat1b& maskT, const std::vector<int>& horizonRow, const std::vector<float>& raisedRow);
// Obstacles have width: per image row, a run of obstacle pixels narrower than
// an object of `minWidth_m` at that row's floor distance (pixels per metre
// from `pxPerMetre`, one value per row) is cleared — a grout line running
// toward the horizon is tall in its column but a few pixels wide. Returns the
// number of pixels cleared.
// When `maskT` is given (the transposed mask) it is cleared in step.
// With `minDepthPx` (per row, the vertical pixels that the same width spans
// along the floor away from the camera; minDepthTable) the test is on the
// run's stroke width on the floor: a floor line crossing the view at a slant
// has a long row run but a short column run, and its width w follows from both
// ((need / row run)^2 + (needDepth / column run)^2 = (min width / w)^2); a
// standing object's column run is tall, so for it the test is the row run's.
int removeNarrowRuns(cv::Mat1b& mask, const std::vector<float>& minWidthPx, cv::Mat1b* maskT = nullptr,
                     const std::vector<float>* minDepthPx = nullptr);
// Per row, the horizontal pixel width of `width_m` at the floor distance of the
// row's centre pixel; 0 where the row does not see the floor.
std::vector<float> minWidthTable(const GroundModel& ground, double width_m);
// Per row, the vertical pixel extent of `width_m` of floor along the bearing of
// the row's centre pixel; 0 where the row does not see the floor.
std::vector<float> minDepthTable(const GroundModel& ground, double width_m);
// Per pixel, the image row of the point `height_m` above the pixel's floor
// point; NaN where the pixel does not see the floor. Column-major (index
// u * height + v): the flat-run filter reads it down each column.
std::vector<float> raisedRowTable(const GroundModel& ground, double height_m);

// Parameters of perception: every registered detector's, the fusion weights
// and the fusion and contact settings.
std::vector<ParamSpec> perceptionParams();
// Keys perception no longer has that old presets may still carry (ignored on load).
std::vector<std::string> retiredPerceptionKeys();

// Per column, the lowest obstacle pixel that lies on the floor within max range.
std::vector<FloorContact> extractContacts(const cv::Mat1b& obstacleMask, const GroundModel& ground,
                                          double maxRange_m);
// As above, but a contact needs a run of at least `minRun_px` obstacle pixels up
// the column (a run that reaches the horizon counts whatever its length).
std::vector<FloorContact> extractContacts(const cv::Mat1b& obstacleMask, const GroundModel& ground,
                                          double maxRange_m, int minRun_px);
// As above, into `out` (its capacity is kept between frames).
// `maskT`, when given, is the mask already transposed (saves the transpose).
void extractContacts(const cv::Mat1b& obstacleMask, const GroundModel& ground, double maxRange_m, int minRun_px,
                     std::vector<FloorContact>& out, const cv::Mat1b* maskT = nullptr);
// Per column, the row of the lowest obstacle run (>= minRun_px) below the
// horizon, or -1 if the column is free up to its horizon.
std::vector<int> contactRowsPerColumn(const cv::Mat1b& obstacleMask, const GroundModel& ground,
                                      int minRun_px);
// The same from the transposed mask (row u = image column u).
std::vector<int> contactRowsPerColumnTransposed(const cv::Mat1b& maskT, const GroundModel& ground, int minRun_px);

}  // namespace sightline
