// The colour detector's connected-floor check (issue 8): the floor is one
// surface that reaches the robot. Floor-coloured pixels without a path of
// floor to the safe region are obstacle, at half resolution throughout.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include "row_bits.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/perception/mask_kernels.hpp"
#include "sightline/perception/segmenter.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kColourCutHeightM{"colour.connected_min_height_m"};
const DoubleParam kFusionMinWidthM{"fusion.min_width_m"};

// The widest line, in half pixels (four pixels of the image), that can part a
// region from the reached floor with the two counting as surfaces that meet
// along it rather than floor parted by an object: an edge in the image is a
// line one to four pixels wide (the optics' blur, the half-resolution pooling)
// at any range, while what the floor runs round (a chair's foot) is the wider
// the nearer it stands.
constexpr int kLineHalfPx = 2;

// map = to where map lies in (above, to), over the full-resolution pixels of
// the half-resolution cells set in `cells`; returns how many pixels rose.
int raiseCells(const cv::Mat1b& cells, float above, float to, cv::Mat1f& map) {
  const int Wh = cells.cols, words = detail::bitWords(Wh);
  thread_local std::vector<std::uint64_t> bits;
  bits.resize(static_cast<size_t>(words));
  int n = 0;
  for (int h = 0; h < cells.rows; ++h) {
    detail::nonzeroBits(cells.ptr<uchar>(h), Wh, bits.data());
    for (int a = detail::nextBit(bits.data(), Wh, 0, true); a < Wh;) {
      const int b = detail::nextBit(bits.data(), Wh, a, false);  // the run is a .. b-1
      const int u0 = 2 * a, u1 = std::min(2 * b, map.cols);
      for (int v = 2 * h; v < std::min(2 * h + 2, map.rows); ++v) {
        float* m = map.ptr<float>(v);
        int u = u0;
#if CV_SIMD128
        const cv::v_float32x4 lo = cv::v_setall_f32(above), hi = cv::v_setall_f32(to);
        for (; u + 4 <= u1; u += 4) {
          const cv::v_float32x4 x = cv::v_load(m + u), rise = (x > lo) & (x < hi);
          cv::v_store(m + u, cv::v_select(rise, hi, x));
          n += std::popcount(static_cast<unsigned>(cv::v_signmask(rise)));
        }
#endif
        for (; u < u1; ++u)
          if (m[u] > above && m[u] < to) m[u] = to, ++n;
      }
      a = detail::nextBit(bits.data(), Wh, b, true);
    }
  }
  return n;
}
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
  // What lies within a line's width of it (kLineHalfPx, and the one-cell rims
  // that the growth leaves on both sides of the line).
  const int nearSide = 2 * (kLineHalfPx + 2) + 1;
  cv::dilate(reachedHalf_, nearHalf_, cv::getStructuringElement(cv::MORPH_RECT, {nearSide, nearSide}));
  out.diagnostics["floor_at_view_edge_px"] = undecideFloorAtViewEdge(passable, out.map);
  const int cleared = raiseUnreachedFloor(floorHalf_, reachedHalf_, 0.5f, out.map);
  out.diagnostics["unconnected_floor_px"] = cleared;
  if (filters) out.diagnostics["upright_ambiguous_px"] = raiseUprightAmbiguous(out.map);
}

// Unreached floor that meets the edge of the view (the image's bottom row or
// a side column) may join the robot's floor outside it: beside a chair whose
// foot stands on the bottom edge the floor runs round the foot, between the
// robot and the image; between two table legs it runs on beside the view. The
// connectivity check has no verdict there, so such floor gets the evidence of
// an undecided pixel, 0.5 (the fusion's other detectors decide, as with the
// chroma space's shadow cap), instead of an obstacle's. Not when the region
// lies just across a line from the reached floor (kLineHalfPx): a line is
// where two surfaces meet (a wall's base, the crease of a panel beside the
// robot), not an object the floor runs round. Floor enclosed within the view
// stays cut off. Returns the pixels set to 0.5.
int ColourDetector::undecideFloorAtViewEdge(const cv::Mat1b& passable, cv::Mat1f& map) {
  const cv::Size half = passable.size();
  if (edgeSeeds_.size() != half) {
    edgeSeeds_ = cv::Mat1b::zeros(half);
    edgeSeeds_.row(half.height - 1).setTo(255);
    edgeSeeds_.col(0).setTo(255);
    edgeSeeds_.col(half.width - 1).setTo(255);
  }
  thread_local cv::Mat1b open, near, across;  // scratch of this call only
  cv::bitwise_not(reachedHalf_, open);
  cv::bitwise_and(open, passable, open);
  const cv::Rect all({0, 0}, half);
  if (floodFill4(open, edgeSeeds_, all, edgeHalf_, fillStack_) == 0) return 0;
  cv::bitwise_and(nearHalf_, edgeHalf_, near);
  if (floodFill4(edgeHalf_, near, all, across, fillStack_) > 0) {
    cv::bitwise_not(across, across);
    cv::bitwise_and(edgeHalf_, across, edgeHalf_);
  }
  // Its rim, as for the reached floor; then its floor pixels only.
  cv::dilate(edgeHalf_, edgeHalf_, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  cv::bitwise_and(edgeHalf_, floorHalf_, edgeHalf_);
  cv::bitwise_not(reachedHalf_, open);
  cv::bitwise_and(edgeHalf_, open, edgeHalf_);
  return raiseCells(edgeHalf_, -1.0f, 0.5f, map);
}

// The colour ramp's upper half (evidence between 0.5 and 1) is the floor's
// uncertain boundary: the fusion reads it as floor unless another detector
// objects. On an upright surface (a wall, a door, a cabinet: from the horizon
// down, its column is unreached all the way) farther than a line's width from
// the reached floor, it is no boundary but the surface's own colour, near the
// floor's (a carpet-toned door): those pixels get evidence 1, as the
// connectivity check already counts them obstacle. A stain or a shadow on the
// floor has floor between it and the horizon and keeps its evidence. Returns
// the pixels raised.
int ColourDetector::raiseUprightAmbiguous(cv::Mat1f& map) {
  const int W2 = reachedHalf_.cols, H2 = reachedHalf_.rows;
  if (visibleHalf_.size() != reachedHalf_.size() || nearHalf_.size() != reachedHalf_.size() ||
      static_cast<int>(horizonHalf_.size()) != W2)
    return 0;
  const bool edge = edgeHalf_.size() == reachedHalf_.size();
  uprightHalf_.create(H2, W2);
  // Per column (0 / 255): the run down from the horizon goes on. A cell
  // continues it when it is visible, neither reached floor nor floor reached
  // from the view's edge, and the cell above continues it or lies above the
  // horizon.
  thread_local std::vector<uchar> rising, none;
  rising.assign(static_cast<size_t>(W2), 0);
  none.assign(static_cast<size_t>(W2), 0);
  const int lowestHorizon = *std::max_element(horizonHalf_.begin(), horizonHalf_.end());
  int h = 0;
  for (bool any = true; h < H2 && (any || h <= lowestHorizon); ++h) {
    const uchar* vis = visibleHalf_.ptr<uchar>(h);
    const uchar* above = h > 0 ? visibleHalf_.ptr<uchar>(h - 1) : none.data();
    const uchar* r = reachedHalf_.ptr<uchar>(h);
    const uchar* e = edge ? edgeHalf_.ptr<uchar>(h) : none.data();
    const uchar* nr = nearHalf_.ptr<uchar>(h);
    uchar* up = rising.data();
    uchar* o = uprightHalf_.ptr<uchar>(h);
    unsigned acc = 0;
    int u = 0;
#if CV_SIMD128
    cv::v_uint8x16 vacc = cv::v_setzero_u8();
    for (; u + 16 <= W2; u += 16) {
      const cv::v_uint8x16 keep = cv::v_load(vis + u) & ~(cv::v_load(r + u) | cv::v_load(e + u));
      const cv::v_uint8x16 x = keep & (cv::v_load(up + u) | ~cv::v_load(above + u));
      cv::v_store(up + u, x);
      cv::v_store(o + u, x & ~cv::v_load(nr + u));
      vacc |= x;
    }
    acc = static_cast<unsigned>(cv::v_signmask(vacc));
#endif
    for (; u < W2; ++u) {
      up[u] = vis[u] & ~(r[u] | e[u]) & (up[u] | static_cast<uchar>(~above[u]));
      o[u] = up[u] & static_cast<uchar>(~nr[u]);
      acc |= up[u];
    }
    any = acc != 0;
  }
  if (h < H2) uprightHalf_.rowRange(h, H2).setTo(0);
  return raiseCells(uprightHalf_, 0.5f, 1.0f, map);
}

}  // namespace sightline
