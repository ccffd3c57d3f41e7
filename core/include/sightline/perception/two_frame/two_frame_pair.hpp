#pragma once
// Shared machinery of the seed 002 two-frame detectors: the current frame in
// undistorted working pixels, the reference chosen from the frame buffer, the
// ground homography between them from odometry (seed 002 eq. 8) and its
// optional refinement by aligning the floor region, which absorbs odometry
// noise. The refinement is a direct (photometric) Gauss-Newton alignment of the
// floor region's textured pixels over the 3 degrees of freedom of planar robot motion (x, y,
// theta of the reference pose): with a fixed mount (seed 002 assumption 2) the
// floor homography has exactly these 3 degrees of freedom, so it cannot lock
// onto an obstacle's plane the way a free 8-DOF homography (ECC) can.
// (OpenCV's findTransformECC lives in opencv_video, which the build does not link.)
//
// Each detector owns one TwoFramePair (its own buffer and buffers).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/perception/detector.hpp"
#include "sightline/perception/two_frame/frame_buffer.hpp"
#include "sightline/perception/two_frame/ground_homography.hpp"

namespace sightline::two_frame {

// Working scale for a camera `width` px wide processed at most `workingWidth` px wide.
inline double workingScale(int width, int workingWidth) {
  return width <= workingWidth || width <= 0 ? 1.0 : static_cast<double>(workingWidth) / width;
}

enum class Refinement { Off = 0, Planar = 1 };

struct RefineParams {
  Refinement mode = Refinement::Planar;
  double maxCorrection_px = 6.0;  // full-resolution pixels, largest accepted change of H
  double maxRange_m = 2.0;        // floor region used for alignment: rays meeting the floor within this range
  // Reads "<prefix>.refine", ".refine_max_correction_px", ".refine_max_range_m".
  static RefineParams read(const ParamValues& p, const std::string& prefix);
};
std::vector<ParamSpec> refineParamSpecs(const std::string& prefix, const std::string& group, Refinement def);

struct PairResult {
  PairStatus status = PairStatus::FirstFrame;
  cv::Matx33d H = cv::Matx33d::eye();  // reference -> current, undistorted working pixels (refined if accepted)
  cv::Matx33d odometryH = cv::Matx33d::eye();
  cv::Vec3d epipole{0, 0, 1};          // current working pixels, homogeneous
  Pose2D refPose, curPose;             // the poses H is built from (refPose refined if accepted)
  double baseline_m = 0, dtheta_rad = 0;
  bool refined = false;                // refinement ran and was accepted
  double refineCorrection_px = 0;      // full-resolution pixels
  int refIndex = -1;
  // Neutral-evidence diagnostics ("pair_status", "neutral_<reason>", baseline ...).
  void addDiagnostics(std::map<std::string, double>& d) const;
};

class TwoFramePair {
 public:
  // Converts the current frame to working images, selects the reference, and
  // computes H. Reads the camera from `in.ground` (its camera model) and the
  // pose from `in.frame->odomPose`. `scale` is the working scale (1 = full
  // size); with `colour` false only the grey working image is made.
  PairResult prepare(const DetectorInput& in, const PairParams& pp, const RefineParams& rp, double scale,
                     bool colour = true);
  // Adds the current frame to the buffer (after the detector used the pair).
  void commit();
  void reset();

  const cv::Mat& currentImage() const { return curImage_; }  // undistorted working BGR (empty unless colour)
  const cv::Mat& currentGray() const { return curGray_; }
  const BufferedFrame& reference(const PairResult& r) const { return buffer_.at(r.refIndex); }
  const UndistortMaps& maps() const { return maps_; }
  const cv::Mat1b& floorMask() const { return floorMask_; }  // working pixels seeing the floor within maxRange_m
  const FrameBuffer& buffer() const { return buffer_; }
  // Pixels of the current working image onto which the reference's floor
  // (rays at least `minDown` below the horizon) maps under h: 255, else 0.
  void validRegion(const CameraModel& cam, const cv::Matx33d& h, cv::Mat1b& out) const;

 private:
  bool refine(const CameraModel& cam, const PairResult& r, const BufferedFrame& ref, const RefineParams& rp,
              cv::Matx33d& h, double& corr, Pose2D& pose);
  void alignmentImage(const cv::Mat& gray, cv::Size es, cv::Mat1f& out);
  void selectAlignmentPoints(cv::Size es);
  void updateFloorMask(const CameraModel& cam, double maxRange_m, bool cameraChanged);

  UndistortMaps maps_;
  FrameBuffer buffer_;
  cv::Mat curImage_, curGray_, fullGray_;
  Pose2D curPose_;
  double curT_ = 0;
  std::uint64_t curSeq_ = 0;
  bool havePose_ = false;
  std::uint64_t lastSeq_ = 0;
  bool anyFrame_ = false;
  cv::Mat1b floorMask_, eccMask_;
  double maskRange_ = -1;
  // Refinement buffers (alignment size, about 160 px wide).
  cv::Mat1f alCur_, alRef_, alGx_, alGy_;
  cv::Mat3f alRefPack_;  // reference grey and its gradients, interleaved
  cv::Mat1b alMask_;     // the floor region at the alignment size
  double alMaskRange_ = -1;
  std::vector<cv::Vec3f> alPoints_;  // (u, v, current grey) of the selected pixels
  cv::Mat alTmp_;
};

}  // namespace sightline::two_frame
