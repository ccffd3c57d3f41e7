#pragma once
// Optional undistortion of each frame (issue 9, seed 001 §2: Li et al.
// undistort before their straight-line methods). When `undistort.enabled` is
// on, the frame is remapped once to the same intrinsics with zero distortion
// (cv::initUndistortRectifyMap cached per camera, cv::remap per frame), so a
// straight floor or wall edge is straight in the image that the detectors —
// Li's Hough wall lines among them — see; the ground model then answers for
// undistorted pixels.
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"
#include "sightline/geometry/ground_model.hpp"

namespace sightline {

// "undistort.enabled" (default off).
std::vector<ParamSpec> undistortParams();

// The same camera with its distortion removed (same size, fx, fy, cx, cy, mount).
CameraModel undistortedCamera(const CameraModel& camera);

class UndistortStage {
 public:
  // Whether the parameters ask for it (off when the table has no such key).
  static bool enabled(const ParamValues& params);
  // The frame as the undistorted camera sees it (a new image; everything else
  // kept). The maps are rebuilt only when the camera changes. A camera without
  // distortion passes the frame through untouched.
  Frame apply(const Frame& frame, const CameraModel& camera);
  // The ground model for undistorted pixels, cached per `raw` model: the
  // analytic model of the undistorted camera; a table measured on the lens's
  // own pixels (lut, four_spot) is looked up at the pixel's distorted position.
  const GroundModel& ground(const GroundModel& raw) const;
  void reset();

 private:
  CameraModel mapsFor_;
  bool haveMaps_ = false;
  cv::Mat map1_, map2_;
  mutable std::uint64_t groundFor_ = 0;  // a cache: ground() is a const question
  mutable std::unique_ptr<GroundModel> ground_;
};

}  // namespace sightline
