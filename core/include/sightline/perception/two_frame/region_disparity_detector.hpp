#pragma once
// Seed 002's method (sec. III-A..D): segment the current frame into colour
// regions (eq. 11), match each region's border pixels in the reference frame
// by border-weighted 5x5 MAD block matching along the epipolar line (sec.
// III-D), and classify the region by its mean border disparity from the floor
// homography (eq. 4): > D obstacle, <= D floor; too few reliable matches (or
// no reference floor there) unknown. Evidence: obstacle 1, floor 0, unknown a
// parameter (0.5). No usable pair: neutral evidence 0.
//
// Matching is done against the reference warped onto the current frame by H,
// so a floor pixel has zero disparity and ||x'' - H x'|| of eqs. 3-4 is the
// distance of the best match from the pixel itself, searched along the line
// through the epipole (the parallax direction of off-floor points).
#include <string>
#include <vector>

#include "sightline/perception/detector.hpp"
#include "sightline/perception/two_frame/region_segmentation.hpp"
#include "sightline/perception/two_frame/two_frame_pair.hpp"

namespace sightline {

class RegionDisparityDetector final : public Detector {
 public:
  enum class RegionClass : unsigned char { Floor = 0, Obstacle = 1, Unknown = 2 };
  std::string name() const override { return "region_disparity"; }
  void detect(const DetectorInput& in, Evidence& out) override;
  void reset() override { pair_.reset(); }
  // Keys "region_disparity.*" (group cites seed 002).
  static std::vector<ParamSpec> params();

  const two_frame::Segmentation& segmentation() const { return seg_; }  // working pixels
  const std::vector<RegionClass>& classes() const { return class_; }
  const std::vector<float>& meanDisparity_px() const { return meanDisp_; }  // full-resolution px, NaN if none
  const two_frame::PairResult& lastPair() const { return last_; }
  const two_frame::TwoFramePair& pair() const { return pair_; }
  const cv::Mat& warpedReference() const { return warped_; }  // grey reference warped by H, working pixels

 private:
  struct MatchParams {
    int search = 8;           // working px along +dir
    int back = 2;             // working px along -dir (noise, H error)
    float uniqueness = 0.9f;  // best < uniqueness * second best
    float maxCost = 40.0f;    // grey levels
    float margin = 3.0f;      // grey levels
  };
  bool matchBorderPixel(int u, int v, const cv::Vec2f& dir, const MatchParams& mp, float& disp) const;
  void classify(const ParamValues& p, int minMatches, double d_px_full);
  void setupCells(int w, int h, int cellPx);
  void matchBorders(const ParamValues& p, double scale, int& attempts, int& matches);

  two_frame::TwoFramePair pair_;
  two_frame::PairResult last_;
  two_frame::RegionSegmenter segmenter_;
  two_frame::Segmentation seg_;
  cv::Mat warped_;
  cv::Mat1b valid_;
  cv::Mat1f evidenceWork_;
  std::vector<RegionClass> class_;
  std::vector<float> meanDisp_, sumDisp_;
  std::vector<int> matched_, seen_, step_;
  std::vector<float> costs_;
  int cellPx_ = 0, ncx_ = 1;
  size_t ncells_ = 1;
  std::vector<float> cellSum_, cellValue_;
  std::vector<int> cellMatched_, cellAbove_, above_;
};

}  // namespace sightline
