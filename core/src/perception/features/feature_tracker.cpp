// Feature tracking for the seed 004 chain (see feature_tracker.hpp).
#include "sightline/perception/features/feature_tracker.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace sightline::features {

FeatureTracker::FeatureTracker() = default;
FeatureTracker::~FeatureTracker() = default;

void FeatureTracker::reset() {
  frame_ = -1;
  held_ = 0;
  std::fill(birth_.begin(), birth_.end(), -1L);
  for (auto& k : keys_) k.clear();
}

int FeatureTracker::currentFeatures() const {
  if (frame_ < 0) return 0;
  if (method_ != FeatureMethod::ShiTomasiLK) return static_cast<int>(keys_[slot(frame_)].size());
  int n = 0;
  for (long b : birth_) n += b >= 0;
  return n;
}

void FeatureTracker::push(const cv::Mat& gray, const TrackerParams& p) {
  CV_Assert(gray.type() == CV_8UC1);
  if (gray.size() != size_ || p.method != method_) {
    size_ = gray.size();
    method_ = p.method;
    extractor_.release();
    matcher_.release();
    reset();
  }
  ++frame_;
  held_ = std::min(held_ + 1, kMaxHistory);
  ratio_ = p.ratio;
  if (method_ == FeatureMethod::ShiTomasiLK)
    pushLk(gray, p);
  else
    pushDescriptors(gray, p);
}

void FeatureTracker::pushLk(const cv::Mat& gray, const TrackerParams& p) {
  const int maxTracks = std::max(p.maxFeatures, 1);
  if (static_cast<int>(birth_.size()) != maxTracks) {
    birth_.assign(maxTracks, -1L);
    pos_.assign(static_cast<size_t>(maxTracks) * kMaxHistory, cv::Point2f());
  }
  const cv::Size win(p.lkWindow_px, p.lkWindow_px);
  cv::buildOpticalFlowPyramid(gray, pyrCur_, win, p.lkLevels, true);
  const int s = slot(frame_), sPrev = slot(frame_ - 1);
  if (frame_ > 0 && !pyrPrev_.empty()) {
    prevPts_.clear();
    trackOf_.clear();
    for (int t = 0; t < maxTracks; ++t)
      if (birth_[t] >= 0) {
        prevPts_.push_back(pos_[static_cast<size_t>(t) * kMaxHistory + sPrev]);
        trackOf_.push_back(t);
      }
    if (!prevPts_.empty()) {
      const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
      cv::calcOpticalFlowPyrLK(pyrPrev_, pyrCur_, prevPts_, nextPts_, status_, err_, win, p.lkLevels, term);
      const bool fb = p.fbMax_px > 0;
      if (fb) {
        backPts_ = prevPts_;  // initial guess: where they were
        cv::calcOpticalFlowPyrLK(pyrCur_, pyrPrev_, nextPts_, backPts_, backStatus_, err_, win, p.lkLevels, term,
                                 cv::OPTFLOW_USE_INITIAL_FLOW);
      }
      const cv::Rect2f inside(0.f, 0.f, static_cast<float>(gray.cols - 1), static_cast<float>(gray.rows - 1));
      for (size_t k = 0; k < prevPts_.size(); ++k) {
        const int t = trackOf_[k];
        bool ok = status_[k] && inside.contains(nextPts_[k]);
        if (ok && fb) {
          const cv::Point2f d = backPts_[k] - prevPts_[k];
          ok = backStatus_[k] && d.x * d.x + d.y * d.y <= p.fbMax_px * p.fbMax_px;
        }
        if (ok)
          pos_[static_cast<size_t>(t) * kMaxHistory + s] = nextPts_[k];
        else
          birth_[t] = -1;
      }
    }
  } else {
    std::fill(birth_.begin(), birth_.end(), -1L);
  }
  // Top up with new Shi-Tomasi corners away from the surviving tracks.
  int alive = 0;
  for (long b : birth_) alive += b >= 0;
  if (alive < maxTracks * 9 / 10) {
    mask_.create(gray.size());
    mask_.setTo(255);
    const int r = std::max(1, static_cast<int>(p.minDistance_px));
    for (int t = 0; t < maxTracks; ++t)
      if (birth_[t] >= 0) cv::circle(mask_, pos_[static_cast<size_t>(t) * kMaxHistory + s], r, cv::Scalar(0), -1);
    detectCorners(gray, maxTracks - alive, p);
    int t = 0;
    for (const cv::Point2f& c : corners_) {
      while (t < maxTracks && birth_[t] >= 0) ++t;
      if (t == maxTracks) break;
      birth_[t] = frame_;
      pos_[static_cast<size_t>(t) * kMaxHistory + s] = c;
    }
  }
  std::swap(pyrPrev_, pyrCur_);
}

// Shi-Tomasi corners (minimum eigenvalue of the structure tensor), one per
// grid cell of the minimum spacing: the strongest above `quality` x the best
// response, outside mask_, strongest first. The same criterion as
// cv::goodFeaturesToTrack, but linear in the image size: on a noisy textured
// floor that sorts tens of thousands of candidates and costs ~30 ms at 640x480.
void FeatureTracker::detectCorners(const cv::Mat& gray, int wanted, const TrackerParams& p) {
  corners_.clear();
  if (wanted <= 0) return;
  cv::cornerMinEigenVal(gray, eig_, 3, 3, cv::BORDER_REPLICATE);
  double maxVal = 0;
  cv::minMaxLoc(eig_, nullptr, &maxVal);
  const float thr = static_cast<float>(std::max(p.quality * maxVal, 1e-7));
  const int cell = std::max(4, static_cast<int>(p.minDistance_px));
  cand_.clear();
  const int border = 3;
  for (int y0 = border; y0 < gray.rows - border; y0 += cell)
    for (int x0 = border; x0 < gray.cols - border; x0 += cell) {
      float best = thr;
      int bx = -1, by = -1;
      const int y1 = std::min(y0 + cell, gray.rows - border), x1 = std::min(x0 + cell, gray.cols - border);
      for (int y = y0; y < y1; ++y) {
        const float* e = eig_.ptr<float>(y);
        const uchar* m = mask_.ptr<uchar>(y);
        for (int x = x0; x < x1; ++x)
          if (e[x] > best && m[x]) best = e[x], bx = x, by = y;
      }
      if (bx >= 0) cand_.push_back({best, cv::Point2f(static_cast<float>(bx), static_cast<float>(by))});
    }
  const size_t n = std::min(cand_.size(), static_cast<size_t>(wanted));
  std::partial_sort(cand_.begin(), cand_.begin() + static_cast<long>(n), cand_.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  for (size_t i = 0; i < n; ++i) corners_.push_back(cand_[i].second);
}

void FeatureTracker::pushDescriptors(const cv::Mat& gray, const TrackerParams& p) {
  if (!extractor_ || extractorFeatures_ != p.maxFeatures) {
    extractorFeatures_ = p.maxFeatures;
    if (method_ == FeatureMethod::Orb) {
      extractor_ = cv::ORB::create(p.maxFeatures);
      matcher_ = cv::BFMatcher::create(cv::NORM_HAMMING);
    } else {
      extractor_ = cv::SIFT::create(p.maxFeatures);
      matcher_ = cv::BFMatcher::create(cv::NORM_L2);
    }
    keys_.assign(kMaxHistory, {});
    desc_.assign(kMaxHistory, cv::Mat());
  }
  const int s = slot(frame_);
  keys_[s].clear();
  extractor_->detectAndCompute(gray, cv::noArray(), keys_[s], desc_[s]);
}

void FeatureTracker::pairs(int age, std::vector<cv::Point2f>& ref, std::vector<cv::Point2f>& cur) {
  ref.clear();
  cur.clear();
  if (age < 1 || age >= held_) return;
  const long refFrame = frame_ - age;
  const int s = slot(frame_), sr = slot(refFrame);
  if (method_ == FeatureMethod::ShiTomasiLK) {
    for (size_t t = 0; t < birth_.size(); ++t)
      if (birth_[t] >= 0 && birth_[t] <= refFrame) {
        ref.push_back(pos_[t * kMaxHistory + sr]);
        cur.push_back(pos_[t * kMaxHistory + s]);
      }
    return;
  }
  if (desc_[s].empty() || desc_[sr].empty() || desc_[sr].rows < 2) return;
  knn_.clear();
  matcher_->knnMatch(desc_[s], desc_[sr], knn_, 2);
  for (const auto& m : knn_) {
    if (m.size() < 2 || m[0].distance > ratio_ * m[1].distance) continue;
    cur.push_back(keys_[s][m[0].queryIdx].pt);
    ref.push_back(keys_[sr][m[0].trainIdx].pt);
  }
}

}  // namespace sightline::features
