#pragma once
// Seed 002 sec. III-C: fast colour region segmentation in two scans. Every
// pixel starts as its own region whose colour is the mean B, G, R of its
// pixels; scanning by rows, a pixel joins the region of a neighbour when all
// three mean colours differ by less than E (eq. 11), updating the mean; the
// second scan labels regions and marks border pixels (a 4-neighbour in another
// region). Satisfies eqs. 9-10: the regions partition the image.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace sightline::two_frame {

struct Segmentation {
  cv::Mat1i labels;                 // 0 .. count-1
  cv::Mat1b border;                 // 255 on border pixels
  std::vector<cv::Vec3f> meanBgr;   // per region
  std::vector<int> area;            // pixels per region
  std::vector<int> borderCount;     // border pixels per region
  int count = 0;
};

class RegionSegmenter {
 public:
  // `bgr` 8UC3; E of eq. 11 in colour levels (seed: 10 to 30). Reuses its buffers.
  void segment(const cv::Mat& bgr, double E, Segmentation& out);

 private:
  int find(int i);
  int tryMerge(int ra, int rb, std::int64_t e16);
  void mergeScan(const cv::Mat& bgr, double E);
  static void markBorders(Segmentation& out);
  std::vector<int> parent_, n_, compact_;
  std::vector<std::int32_t> sum_;  // B, G, R sums per region root
};

}  // namespace sightline::two_frame
