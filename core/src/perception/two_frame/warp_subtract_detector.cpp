#include "sightline/perception/two_frame/warp_subtract_detector.hpp"

#include <opencv2/imgproc.hpp>

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const IntParam kWarpSubtractBlurPx{"warp_subtract.blur_px"};
const BoolParam kWarpSubtractColour{"warp_subtract.colour"};
const DoubleParam kWarpSubtractThreshold{"warp_subtract.threshold"};
const IntParam kWarpSubtractWorkingWidthPx{"warp_subtract.working_width_px"};
}  // namespace

using namespace two_frame;

std::vector<ParamSpec> WarpSubtractDetector::params() {
  const std::string g = "Warp and subtract (seed 002 eqs. 1-2)";
  std::vector<ParamSpec> s{
      {"warp_subtract.enabled", "Warp and subtract", "", ParamType::Bool, 0, 0, 1, 1,
       "Inverse perspective mapping of seed 002: warp the reference frame by the odometry floor homography and "
       "subtract.",
       g, {}},
      {"warp_subtract.threshold", "Difference threshold", "grey levels", ParamType::Double, 30, 1, 255, 1,
       "Delta of seed 002 eq. 2: a pixel whose value differs from the warped reference by at least this is an "
       "obstacle.",
       g, {}},
      {"warp_subtract.colour", "Colour difference", "", ParamType::Bool, 0, 0, 1, 1,
       "Compare B, G, R (largest channel difference) instead of grey levels; slower.", g, {}},
      {"warp_subtract.blur_px", "Pre-blur", "px", ParamType::Int, 3, 1, 9, 2,
       "Box blur of both images before the difference (1 = none): tolerates sub-pixel misregistration on "
       "textured floors.",
       g, {}},
      {"warp_subtract.working_width_px", "Working width", "px", ParamType::Int, 320, 80, 1920, 16,
       "Images wider than this are processed at this width (undistortion and scaling in one remap; seed 002 "
       "worked at 320x240).",
       g, {}},
  };
  for (auto& p : pairParamSpecs("warp_subtract", g)) s.push_back(p);
  for (auto& p : refineParamSpecs("warp_subtract", g, Refinement::Off)) s.push_back(p);
  return s;
}

void WarpSubtractDetector::detect(const DetectorInput& in, Evidence& out) {
  const ParamValues& p = *in.params;
  out.diagnostics.clear();
  const cv::Size full = in.frame ? in.frame->image.size() : cv::Size();
  const bool colour = p.get(kWarpSubtractColour);
  last_ = pair_.prepare(in, PairParams::read(p, "warp_subtract"), RefineParams::read(p, "warp_subtract"),
                        workingScale(full.width, p.get(kWarpSubtractWorkingWidthPx)), colour);
  last_.addDiagnostics(out.diagnostics);
  out.map.create(full);
  if (last_.status != PairStatus::Ok) {
    out.map.setTo(0);  // neutral: never a false obstacle without a pair
    pair_.commit();
    return;
  }
  const BufferedFrame& ref = pair_.reference(last_);
  const cv::Mat& refImg = colour ? ref.image : ref.gray;
  const cv::Mat& curImg = colour ? pair_.currentImage() : pair_.currentGray();
  const cv::Size ws = curImg.size();
  // Seed 002 eq. 1: warped(x) = pi'(H^-1 x), H reference -> current.
  cv::warpPerspective(refImg, warped_, cv::Mat(last_.H), ws, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  const int blur = p.get(kWarpSubtractBlurPx) | 1;
  const cv::Mat* a = &curImg;
  if (blur > 1) {
    cv::blur(warped_, warped_, cv::Size(blur, blur));
    cv::blur(curImg, cur_, cv::Size(blur, blur));
    a = &cur_;
  }
  // Seed 002 eq. 2: |pi(x) - pi'(x')| >= Delta -> obstacle.
  cv::absdiff(*a, warped_, diff_);
  if (colour) {
    cv::split(diff_, ch_);
    cv::max(ch_[0], ch_[1], diffMax_);
    cv::max(diffMax_, ch_[2], diffMax_);
  } else {
    diffMax_ = diff_;
  }
  const double delta = p.get(kWarpSubtractThreshold);
  cv::threshold(diffMax_, binary_, delta - 0.5, 255, cv::THRESH_BINARY);
  pair_.validRegion(in.ground->camera(), last_.H, valid_);
  cv::bitwise_and(binary_, valid_, binary_);
  pair_.maps().toCamera(binary_, binaryCam_, cv::INTER_NEAREST);
  binaryCam_.convertTo(out.map, CV_32F, 1.0 / 255.0);
  const double validPx = cv::countNonZero(valid_);
  out.diagnostics["valid_fraction"] = validPx / static_cast<double>(valid_.total());
  out.diagnostics["obstacle_fraction_of_valid"] = validPx > 0 ? cv::countNonZero(binary_) / validPx : 0.0;
  pair_.commit();
}

}  // namespace sightline
