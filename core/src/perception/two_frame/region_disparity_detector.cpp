#include "sightline/perception/two_frame/region_disparity_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const IntParam kRegionDisparityCellMinMatches{"region_disparity.cell_min_matches"};
const IntParam kRegionDisparityCellPx{"region_disparity.cell_px"};
const DoubleParam kRegionDisparityColourThreshold{"region_disparity.colour_threshold"};
const DoubleParam kRegionDisparityDisparityThresholdPx{"region_disparity.disparity_threshold_px"};
const IntParam kRegionDisparityMinMatches{"region_disparity.min_matches"};
const DoubleParam kRegionDisparityObstacleFraction{"region_disparity.obstacle_fraction"};
const IntParam kRegionDisparitySamplesPerRegion{"region_disparity.samples_per_region"};
const IntParam kRegionDisparitySearchPx{"region_disparity.search_px"};
const ChoiceParam kRegionDisparityStatistic{"region_disparity.statistic"};
const DoubleParam kRegionDisparityUniqueness{"region_disparity.uniqueness"};
const DoubleParam kRegionDisparityUniquenessMargin{"region_disparity.uniqueness_margin"};
const DoubleParam kRegionDisparityUnknownEvidence{"region_disparity.unknown_evidence"};
const IntParam kRegionDisparityWorkingWidthPx{"region_disparity.working_width_px"};
}  // namespace

using namespace two_frame;

std::vector<ParamSpec> RegionDisparityDetector::params() {
  const std::string g = "Region disparity (seed 002 sec. III)";
  std::vector<ParamSpec> s{
      {"region_disparity.enabled", "Region disparity", "", ParamType::Bool, 0, 0, 1, 1,
       "Seed 002: colour regions classified as floor or obstacle by the mean disparity of their border pixels "
       "from the odometry floor homography.",
       g, {}},
      {"region_disparity.colour_threshold", "Region colour threshold E", "levels", ParamType::Double, 20, 1, 100, 1,
       "E of seed 002 eq. 11: neighbouring regions merge when each mean colour differs by less than this "
       "(seed: 10 to 30).",
       g, {}},
      {"region_disparity.disparity_threshold_px", "Disparity threshold D", "px", ParamType::Double, 2.0, 0.1, 20,
       0.1, "D of seed 002 eq. 4: a region whose mean border disparity exceeds this is an obstacle (camera pixels).",
       g, {}},
      {"region_disparity.search_px", "Epipolar search range", "px", ParamType::Int, 16, 2, 64, 1,
       "Block matching searches this far along the epipolar line, in the direction points above the floor are "
       "displaced (camera pixels).", g, {}},
      {"region_disparity.samples_per_region", "Border samples per region", "", ParamType::Int, 48, 4, 1000, 4,
       "At most this many border pixels of a region are matched (evenly spaced along the border).", g, {}},
      {"region_disparity.min_matches", "Minimum matches", "", ParamType::Int, 3, 1, 100, 1,
       "A region with fewer reliable border matches is unknown.", g, {}},
      {"region_disparity.uniqueness", "Uniqueness ratio", "", ParamType::Double, 0.9, 0.5, 1, 0.01,
       "A match counts only if its cost is below this fraction of the best cost at other disparities "
       "(seed 002 sec. III-D: uniqueness constraint).",
       g, {}},
      {"region_disparity.uniqueness_margin", "Uniqueness margin", "levels", ParamType::Double, 3, 0, 50, 0.5,
       "...and by at least this many grey levels (weighted MAD); rejects matches along edges parallel to the "
       "epipolar line.",
       g, {}},
      {"region_disparity.statistic", "Region statistic", "", ParamType::Choice, 1, 0, 1, 1,
       "mean: seed 002 eq. 4, mean border disparity > D. fraction: at least the obstacle fraction of the border "
       "matches have disparity > D (the floor contact of an obstacle has zero disparity and dilutes the mean).",
       g, {"mean", "fraction"}},
      {"region_disparity.obstacle_fraction", "Obstacle fraction", "", ParamType::Double, 0.3, 0.01, 1, 0.01,
       "With the fraction statistic: share of a region's border matches with disparity > D that makes it an "
       "obstacle.",
       g, {}},
      {"region_disparity.cell_px", "Classification cell", "px", ParamType::Int, 32, 0, 512, 8,
       "Regions are classified separately in each cell of this size (working pixels) where the cell holds enough "
       "of the region's border matches, so that one region spanning floor and obstacle is split; 0 = whole "
       "regions as in seed 002.",
       g, {}},
      {"region_disparity.cell_min_matches", "Matches per cell", "", ParamType::Int, 8, 1, 200, 1,
       "A region's part in one cell is classified on its own only with at least this many matches.", g, {}},
      {"region_disparity.unknown_evidence", "Unknown region evidence", "", ParamType::Double, 0.5, 0, 1, 0.05,
       "Evidence given to regions that could not be classified.", g, {}},
      {"region_disparity.working_width_px", "Working width", "px", ParamType::Int, 320, 80, 1920, 16,
       "Images wider than this are processed at this width (undistortion and scaling in one remap; seed 002 "
       "worked at 320x240).",
       g, {}},
  };
  for (auto& p : pairParamSpecs("region_disparity", g)) s.push_back(p);
  for (auto& p : refineParamSpecs("region_disparity", g, Refinement::Planar)) s.push_back(p);
  return s;
}

bool RegionDisparityDetector::matchBorderPixel(int u, int v, const cv::Vec2f& dir, const MatchParams& mp,
                                               float& disp) const {
  // Seed 002 sec. III-D: MAD(dx, dy) = 1/25 sum_B w |pi(u,v) - pi'(u+dx, v+dy)|,
  // w = 2 on border pixels of pi, 1 elsewhere; (dx, dy) along the epipolar line.
  const cv::Mat& cur = pair_.currentGray();
  int a[25], wgt[25];
  for (int j = -2, k = 0; j <= 2; ++j) {
    const uchar* cr = cur.ptr<uchar>(v + j);
    const uchar* br = seg_.border.ptr<uchar>(v + j);
    for (int i = -2; i <= 2; ++i, ++k) {
      a[k] = cr[u + i];
      wgt[k] = br[u + i] ? 2 : 1;
    }
  }
  // Points above the floor appear in the warped reference displaced from the
  // pixel along +dir (x_c = H x_r + gamma e with gamma > 0 on the camera's side
  // of the floor plane), so the search covers [-back, search] steps along dir:
  // one-sided, which halves the room for mismatches on periodic texture.
  const int n = mp.search + mp.back + 1;
  float* cost = const_cast<float*>(costs_.data());
  const int wcols = warped_.cols, wrows = warped_.rows;
  int best = -1;
  for (int si = 0; si < n; ++si) {
    const int s = si - mp.back;
    const int du = static_cast<int>(std::lround(s * dir[0])), dv = static_cast<int>(std::lround(s * dir[1]));
    const int uu = u + du, vv = v + dv;
    if (uu < 2 || vv < 2 || uu >= wcols - 2 || vv >= wrows - 2) {
      cost[si] = std::numeric_limits<float>::infinity();
      continue;
    }
    int sum = 0;
    for (int j = -2, k = 0; j <= 2; ++j) {
      const uchar* wr = warped_.ptr<uchar>(vv + j) + uu;
      for (int i = -2; i <= 2; ++i, ++k) sum += wgt[k] * std::abs(a[k] - wr[i]);
    }
    cost[si] = static_cast<float>(sum) / 25.0f;
    if (best < 0 || cost[si] < cost[best]) best = si;
  }
  if (best < 0 || cost[best] > mp.maxCost) return false;
  float second = std::numeric_limits<float>::infinity();
  for (int si = 0; si < n; ++si)
    if (std::abs(si - best) > 1) second = std::min(second, cost[si]);
  // Uniqueness (seed 002 sec. III-D): the best cost must stand out from every
  // cost at least two steps away, by a ratio and by an absolute margin; a
  // flat cost curve (an edge along the epipolar line: the aperture problem) fails.
  if (!std::isfinite(second) || !(cost[best] < mp.uniqueness * second) || second - cost[best] < mp.margin)
    return false;
  float sub = static_cast<float>(best - mp.back);
  if (best > 0 && best + 1 < n && std::isfinite(cost[best - 1]) && std::isfinite(cost[best + 1])) {
    const float c0 = cost[best - 1], c1 = cost[best], c2 = cost[best + 1];
    const float den = c0 - 2 * c1 + c2;
    if (den > 1e-6f) sub += 0.5f * (c0 - c2) / den;  // parabola through the three costs
  }
  disp = sub;  // signed: floor noise averages out in the region mean
  return true;
}

void RegionDisparityDetector::classify(const ParamValues& p, int minMatches, double d_px_full) {
  // Seed 002 eq. 4: mean over the region's border pixels of ||x'' - H x'|| vs D.
  const float s = static_cast<float>(pair_.maps().scale());
  const float unknown = static_cast<float>(p.get(kRegionDisparityUnknownEvidence));
  const auto value = [&](RegionClass c) {
    return c == RegionClass::Obstacle ? 1.0f : c == RegionClass::Floor ? 0.0f : unknown;
  };
  const size_t nreg = static_cast<size_t>(seg_.count);
  const int cellMin = p.get(kRegionDisparityCellMinMatches);
  // Seed 002 eq. 4 (statistic "mean"): mean border disparity > D. Statistic
  // "fraction" (an extension): at least a share q of the border matches have
  // disparity > D -- an obstacle's border includes its floor contact, where the
  // disparity is zero, and the mean dilutes the rest.
  const bool useMean = p.index(kRegionDisparityStatistic) == 0;
  const double q = p.get(kRegionDisparityObstacleFraction);
  const auto isObstacle = [&](float mean, int above, int matched) {
    return useMean ? mean > d_px_full : above >= q * matched;
  };
  class_.assign(nreg, RegionClass::Unknown);
  meanDisp_.assign(nreg, std::numeric_limits<float>::quiet_NaN());
  for (size_t k = 0; k < nreg; ++k) {
    if (matched_[k] < minMatches) continue;
    const float mean = sumDisp_[k] / static_cast<float>(matched_[k]) / s;
    meanDisp_[k] = mean;
    class_[k] = isObstacle(mean, above_[k], matched_[k]) ? RegionClass::Obstacle : RegionClass::Floor;
  }
  // Per region and cell: its own class where the cell holds enough matches of
  // the region's border, else the region's.
  cellValue_.resize(cellSum_.size());
  for (size_t k = 0; k < nreg; ++k)
    for (size_t c = 0; c < ncells_; ++c) {
      const size_t i = k * ncells_ + c;
      RegionClass rc = class_[k];
      if (cellMatched_[i] >= std::max(minMatches, cellMin))
        rc = isObstacle(cellSum_[i] / static_cast<float>(cellMatched_[i]) / s, cellAbove_[i], cellMatched_[i])
                 ? RegionClass::Obstacle
                 : RegionClass::Floor;
      cellValue_[i] = value(rc);
    }
}

void RegionDisparityDetector::setupCells(int w, int h, int cellPx) {
  // Regions are classified per cell of the image (an extension of seed 002):
  // one region can span floor and obstacle (a grout network running up a box
  // painted like the floor), and the mean of eq. 4 over the whole region would
  // then decide for both.
  const size_t nreg = static_cast<size_t>(seg_.count);
  cellPx_ = cellPx;
  if (cellPx <= 0) {
    ncx_ = 1;
    ncells_ = 1;
  } else {
    ncx_ = (w + cellPx - 1) / cellPx;
    ncells_ = static_cast<size_t>(ncx_) * static_cast<size_t>((h + cellPx - 1) / cellPx);
    if (nreg * ncells_ > 4000000) ncells_ = 1, ncx_ = 1, cellPx_ = 0;  // pathological segmentations
  }
  cellSum_.assign(nreg * ncells_, 0.0f);
  cellMatched_.assign(nreg * ncells_, 0);
  cellAbove_.assign(nreg * ncells_, 0);
}

void RegionDisparityDetector::matchBorders(const ParamValues& p, double scale, int& attempts, int& matches) {
  // Border pixels of every region (evenly subsampled), matched along the
  // epipolar line; per region and per cell: matches, disparity sum, and
  // matches with disparity above D.
  const int w = seg_.labels.cols, h = seg_.labels.rows;
  MatchParams mp;
  mp.search = std::max(1, static_cast<int>(std::lround(p.get(kRegionDisparitySearchPx) * scale)));
  mp.uniqueness = static_cast<float>(p.get(kRegionDisparityUniqueness));
  mp.margin = static_cast<float>(p.get(kRegionDisparityUniquenessMargin));
  costs_.resize(static_cast<size_t>(mp.search + mp.back + 1));
  const int samples = p.get(kRegionDisparitySamplesPerRegion);
  const size_t nreg = static_cast<size_t>(seg_.count);
  setupCells(w, h, p.get(kRegionDisparityCellPx));
  const double cellArea = cellPx_ > 0 ? static_cast<double>(cellPx_) * cellPx_ : static_cast<double>(w) * h;
  step_.resize(nreg);
  for (size_t r = 0; r < nreg; ++r) {
    // `samples` per region, and as many again per cell the region covers.
    const int want = samples * std::max(1, static_cast<int>(seg_.area[r] / cellArea));
    step_[r] = std::max(1, (seg_.borderCount[r] + want - 1) / want);
  }
  seen_.assign(nreg, 0);
  matched_.assign(nreg, 0);
  sumDisp_.assign(nreg, 0.0f);
  above_.assign(nreg, 0);
  const float dWork = static_cast<float>(p.get(kRegionDisparityDisparityThresholdPx) * scale);
  for (int v = 2; v < h - 2; ++v) {
    const uchar* b = seg_.border.ptr<uchar>(v);
    const uchar* ok = valid_.ptr<uchar>(v);
    const int* lab = seg_.labels.ptr<int>(v);
    for (int u = 2; u < w - 2; ++u) {
      if (!b[u] || !ok[u]) continue;
      const size_t l = static_cast<size_t>(lab[u]);
      if (seen_[l]++ % step_[l] != 0) continue;
      ++attempts;
      float d = 0;
      if (matchBorderPixel(u, v, epipolarDirection(last_.epipole, u, v), mp, d)) {
        ++matches;
        ++matched_[l];
        sumDisp_[l] += d;
        above_[l] += d > dWork;
        const size_t cell = cellPx_ > 0 ? static_cast<size_t>((v / cellPx_) * ncx_ + u / cellPx_) : 0;
        ++cellMatched_[l * ncells_ + cell];
        cellSum_[l * ncells_ + cell] += d;
        cellAbove_[l * ncells_ + cell] += d > dWork;
      }
    }
  }
}

void RegionDisparityDetector::detect(const DetectorInput& in, Evidence& out) {
  const ParamValues& p = *in.params;
  out.diagnostics.clear();
  const cv::Size full = in.frame ? in.frame->image.size() : cv::Size();
  last_ = pair_.prepare(in, PairParams::read(p, "region_disparity"), RefineParams::read(p, "region_disparity"),
                        workingScale(full.width, p.get(kRegionDisparityWorkingWidthPx)), true);
  last_.addDiagnostics(out.diagnostics);
  out.map.create(full);
  if (last_.status != PairStatus::Ok) {
    out.map.setTo(0);  // neutral: never a false obstacle without a pair
    seg_.count = 0;
    class_.clear();
    pair_.commit();
    return;
  }
  const double scale = pair_.maps().scale();
  segmenter_.segment(pair_.currentImage(), p.get(kRegionDisparityColourThreshold), seg_);
  const BufferedFrame& ref = pair_.reference(last_);
  cv::warpPerspective(ref.gray, warped_, cv::Mat(last_.H), pair_.currentGray().size(), cv::INTER_LINEAR,
                      cv::BORDER_REPLICATE);
  pair_.validRegion(in.ground->camera(), last_.H, valid_);

  int attempts = 0, matches = 0;
  matchBorders(p, scale, attempts, matches);
  classify(p, p.get(kRegionDisparityMinMatches), p.get(kRegionDisparityDisparityThresholdPx));
  const int w = seg_.labels.cols, h = seg_.labels.rows;
  evidenceWork_.create(h, w);
  int nObs = 0, nFloor = 0;
  for (int r = 0; r < seg_.count; ++r) {
    nObs += class_[static_cast<size_t>(r)] == RegionClass::Obstacle;
    nFloor += class_[static_cast<size_t>(r)] == RegionClass::Floor;
  }
  for (int v = 0; v < h; ++v) {
    const int* lab = seg_.labels.ptr<int>(v);
    float* e = evidenceWork_.ptr<float>(v);
    const size_t rowCell = cellPx_ > 0 ? static_cast<size_t>((v / cellPx_) * ncx_) : 0;
    for (int u = 0; u < w; ++u) {
      const size_t cell = cellPx_ > 0 ? rowCell + static_cast<size_t>(u / cellPx_) : 0;
      e[u] = cellValue_[static_cast<size_t>(lab[u]) * ncells_ + cell];
    }
  }
  pair_.maps().toCamera(evidenceWork_, out.map, cv::INTER_NEAREST);
  out.diagnostics["regions"] = seg_.count;
  out.diagnostics["obstacle_regions"] = nObs;
  out.diagnostics["floor_regions"] = nFloor;
  out.diagnostics["unknown_regions"] = seg_.count - nObs - nFloor;
  out.diagnostics["border_samples"] = attempts;
  out.diagnostics["border_matches"] = matches;
  pair_.commit();
}

}  // namespace sightline
