#pragma once
// Feature detection and tracking over a short history of frames, for the
// two-view IPT classifier of seed 004. Seed 004 uses SIFT; its sec. 5 leaves
// the detector open ("it becomes necessary to explore different choices ...
// execution time"), so the default is Shi-Tomasi corners tracked frame to
// frame by pyramidal Lucas-Kanade with a forward-backward check, which keeps
// the whole chain within its time budget; ORB and SIFT (descriptor matching
// with Lowe's ratio test) are selectable.
#include <memory>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

namespace sightline::features {

enum class FeatureMethod { ShiTomasiLK = 0, Orb = 1, Sift = 2 };

struct TrackerParams {
  FeatureMethod method = FeatureMethod::ShiTomasiLK;
  int maxFeatures = 300;
  double quality = 0.01;        // Shi-Tomasi quality level (fraction of the best corner)
  double minDistance_px = 8;    // minimum spacing of corners
  int lkWindow_px = 15;         // LK window side
  int lkLevels = 2;             // LK pyramid levels above the base
  double fbMax_px = 1.0;        // forward-backward error limit; 0 = no backward pass
  double ratio = 0.8;           // descriptor modes: Lowe's ratio test
};

class FeatureTracker {
 public:
  static constexpr int kMaxHistory = 32;

  FeatureTracker();
  ~FeatureTracker();
  void reset();
  // Adds the next frame (8-bit grey, same size as the previous ones, or the
  // history restarts) and tracks / detects its features.
  void push(const cv::Mat& gray, const TrackerParams& p);
  // Frames held, the current one included (at most kMaxHistory).
  int frames() const { return held_; }
  // Matched pixels between the frame `age` frames before the current one
  // (1 <= age < frames()) and the current frame. Vectors are overwritten.
  void pairs(int age, std::vector<cv::Point2f>& ref, std::vector<cv::Point2f>& cur);
  // Features of the current frame (tracked or detected).
  int currentFeatures() const;

 private:
  void pushLk(const cv::Mat& gray, const TrackerParams& p);
  void pushDescriptors(const cv::Mat& gray, const TrackerParams& p);
  void detectCorners(const cv::Mat& gray, int wanted, const TrackerParams& p);
  int slot(long frame) const { return static_cast<int>(frame % kMaxHistory); }

  FeatureMethod method_ = FeatureMethod::ShiTomasiLK;
  cv::Size size_;
  long frame_ = -1;  // index of the current frame
  int held_ = 0;
  double ratio_ = 0.8;

  // LK tracks: per track its birth frame (-1 = free) and one position per history slot.
  std::vector<long> birth_;
  std::vector<cv::Point2f> pos_;  // track * kMaxHistory + slot
  std::vector<cv::Mat> pyrPrev_, pyrCur_;
  std::vector<cv::Point2f> prevPts_, nextPts_, backPts_, corners_;
  std::vector<int> trackOf_;
  std::vector<uchar> status_, backStatus_;
  std::vector<float> err_;
  cv::Mat1b mask_;
  cv::Mat1f eig_;
  std::vector<std::pair<float, cv::Point2f>> cand_;

  // Descriptor modes: keypoints and descriptors per history slot.
  cv::Ptr<cv::Feature2D> extractor_;
  int extractorFeatures_ = 0;
  std::vector<std::vector<cv::KeyPoint>> keys_;
  std::vector<cv::Mat> desc_;
  cv::Ptr<cv::DescriptorMatcher> matcher_;
  std::vector<std::vector<cv::DMatch>> knn_;
};

}  // namespace sightline::features
