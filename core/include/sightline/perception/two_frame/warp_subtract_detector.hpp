#pragma once
// Seed 002's baseline (sec. III-A, eqs. 1-2; inverse perspective mapping):
// warp the reference frame onto the current one by the ground homography,
// take the absolute difference and threshold it: |pi(x) - pi'(H^-1 x)| >= Delta
// is obstacle evidence (1), below is floor (0). Pixels the reference floor does
// not cover, and frames without a usable pair, get neutral evidence 0.
#include <string>
#include <vector>

#include "sightline/perception/detector.hpp"
#include "sightline/perception/two_frame/two_frame_pair.hpp"

namespace sightline {

class WarpSubtractDetector final : public Detector {
 public:
  std::string name() const override { return "warp_subtract"; }
  void detect(const DetectorInput& in, Evidence& out) override;
  void reset() override { pair_.reset(); }
  // Keys "warp_subtract.*" (group cites seed 002).
  static std::vector<ParamSpec> params();

  const two_frame::PairResult& lastPair() const { return last_; }
  const two_frame::TwoFramePair& pair() const { return pair_; }

 private:
  two_frame::TwoFramePair pair_;
  two_frame::PairResult last_;
  cv::Mat warped_, cur_, diff_, diffMax_;
  std::vector<cv::Mat> ch_{3};
  cv::Mat1b valid_, binary_, binaryCam_;
};

}  // namespace sightline
