#pragma once
// Geometric verification of the appearance obstacle mask over two frames
// (issue 8; the floor homography of seed 002 eq. 8, the floor/obstacle test of
// seed 004: a point that is not where the floor homography puts it is not on
// the floor).
//
// The reference frame (pair selection of seed 002) is warped onto the current
// one by the floor homography (odometry, refined by aligning the floor region
// over the planar motion, so odometry noise is absorbed). Everything that lies
// in the floor plane (a cast shadow, tile grout, a carpet pattern, a painted
// line) then coincides with the current image; everything that stands up from
// it shows parallax along the epipolar line. The refinement's correction is
// bounded in the pose (geometry.refine_max_shift_m, _turn_deg: what odometry
// errs over one pair), not by its pixel shift near the robot; beyond the bound
// it aligned to something else than the floor and the odometry homography is
// used. Per working pixel:
//   consistent  the image has structure (gradient >= min_gradient) and the
//               warped reference agrees to better than consistent_px of motion;
//   violating   the residual exceeds both min_residual and violation_px of
//               motion at the local gradient (supported by 3 such neighbours).
// At a few violating pixels per column the parallax is measured by 1-D block
// matching along the epipolar line, which gives the 3-D point (the ray and
// the two views) and so its height above the floor and its floor contact
// straight below it. Then, per image column:
//   promote  points at least min_height_m high give an obstacle from the point
//            down to its contact, even where the colour is the floor's;
//   trim     appearance obstacle nearer than that contact, with floor-consistent
//            structure and no violation in it, is floor (a shadow cast toward
//            the robot, a grout line in front of an obstacle);
//   demote   an appearance obstacle run with floor above it, consistent
//            structure at its top, no violation in it, whose top would move by
//            at least min_parallax_px if it stood up, is floor.
// Without a pair (no odometry, start-up, stopped, turning) nothing is changed:
// the appearance result stands.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/perception/detector.hpp"
#include "sightline/perception/two_frame/two_frame_pair.hpp"

namespace sightline::two_frame {

struct VerifyStats {
  PairStatus status = PairStatus::FirstFrame;
  bool ran = false;
  int consistentPx = 0, violatingPx = 0;  // working pixels
  int matched = 0, raisedPoints = 0;      // parallax measurements, of them above min height
  int promotedPx = 0, demotedPx = 0;      // camera pixels changed in the mask
  PairResult pair;
};

class FloorVerifier {
 public:
  enum State : unsigned char { None = 0, Consistent = 1, Violating = 2 };
  // Keys "geometry.*" (the switch "geometry.verify", thresholds, pair selection
  // and refinement as the seed 002 detectors).
  static std::vector<ParamSpec> params();
  // Verifies `mask` (camera pixels, 255 obstacle) of the frame in `in` in
  // place; buffers the frame whenever it has an odometry pose.
  VerifyStats apply(const DetectorInput& in, cv::Mat1b& mask);
  void reset() { pair_.reset(); }

  const cv::Mat1b& states() const { return state_; }        // State per working pixel
  const cv::Mat1b& promoted() const { return promote_; }    // 255 promoted, working pixels
  const cv::Mat1b& demoted() const { return demote_; }      // 255 demoted, working pixels
  const TwoFramePair& pair() const { return pair_; }

 private:
  struct Settings;
  struct Column;
  void rejectImplausibleRefinement(const ParamValues& p);
  void classifyPixels(const Settings& s);
  void updateGeometry(const CameraModel& cam, double maxRange_m);
  bool measurePoint(const Settings& s, int u, int v, cv::Point3d& point, cv::Point2d& base) const;
  void verifyColumn(const Settings& s, int u, Column& c);
  std::vector<Column> raisedColumns(const Settings& s, VerifyStats& st);
  void applyChanges(cv::Mat1b& mask, VerifyStats& st);
  double standingParallax(int u, int top, int bottom) const;

  TwoFramePair pair_;
  PairResult last_;
  Pose2D refPose_, curPose_;
  cv::Mat warped_, curBlur_, refBlur_;
  cv::Mat1b valid_, state_, grad_, support_, maskW_, promote_, demote_, changeCam_;
  cv::Mat tmp_;
  // Per camera and working scale.
  cv::Size geomSize_;
  double geomScale_ = 0, geomRange_ = -1;
  std::vector<int> floorTop_;        // per working column: first row whose ray sees the floor
  std::vector<int> rangeTop_;        // per working column: first row seeing the floor within max range
  cv::Matx33d kInv_, kS_;            // working undistorted pixels <-> normalised camera rays
  cv::Matx33d robotFromCam_, camFromRobot_;
  cv::Vec3d camPos_;
  std::vector<float> costs_;
};

}  // namespace sightline::two_frame
