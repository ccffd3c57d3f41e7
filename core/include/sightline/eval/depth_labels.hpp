#pragma once
// Floor / obstacle labels derived from a registered depth image, for scoring
// the detectors on real RGB-D frames: decode the depth, back-project, fit the
// floor plane by RANSAC on the lower image, call a pixel floor when its 3-D
// point lies within a few centimetres of the plane, and read the camera's
// height, pitch and roll off the plane so that the pipeline's ground model
// applies to the frame. Such labels are "derived from depth", not hand labels.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/geometry/camera_model.hpp"

namespace sightline {

// How a dataset stores depth in its 16-bit images.
enum class DepthEncoding {
  TumPng,        // TUM RGB-D: metres = value / 5000
  SunRotated,    // SUN RGB-D: mm = value rotated right by 3 bits
  NyuDisparity,  // NYU Depth v2 raw (Kinect disparity) as read from its PGM: swap the two bytes
                 // (the dump is little-endian in a big-endian format), then metres = 351.3 / (1092.5 - d)
};

// 16-bit raw values (CV_16UC1, already in host byte order) -> metres (CV_32FC1);
// 0 where the value is missing or decodes outside (0.1 m, 12 m).
cv::Mat1f decodeDepth(const cv::Mat& raw16, DepthEncoding enc);
// One raw value, as decodeDepth (0 = invalid).
double decodeDepthValue(std::uint16_t raw, DepthEncoding enc);

// A 16-bit single-channel image (PNG, or binary PGM whose big-endian samples
// OpenCV returns in host order) -> CV_16UC1, read by cv::imread(IMREAD_ANYDEPTH).
// Empty Mat and a message naming the file and the problem on error.
cv::Mat readDepth16(const std::string& path, std::string& error);

// Plane n.p + d = 0 with |n| = 1.
struct Plane {
  Eigen::Vector3d n{0, -1, 0};
  double d = 0;
  double distance(const Eigen::Vector3d& p) const { return n.dot(p) + d; }
};

struct PlaneFitOptions {
  int iterations = 400;
  double inlierDistance_m = 0.02;
  // Accept only planes whose normal is within this angle of `expectedNormal`
  // (keeps RANSAC from choosing a wall); <= 0 disables the check.
  double maxTilt_deg = 50;
  Eigen::Vector3d expectedNormal{0, -1, 0};  // camera frame: "up" is -y for a level camera
  std::uint64_t seed = 1;
};

struct PlaneFitResult {
  bool ok = false;
  Plane plane;
  int inliers = 0;
  double rms_m = 0;  // of the inliers after refinement
  std::string error;
};

// RANSAC over 3-point samples, then a least-squares refit on the inliers. The
// normal is oriented toward the origin (the camera): d > 0 for a floor below it.
PlaneFitResult fitPlaneRansac(const std::vector<Eigen::Vector3d>& points, const PlaneFitOptions& opt);

// Camera mount (height, pitch, roll; yaw and offsets 0) of a camera at the
// origin of its own frame above `floor` (normal toward the camera).
Mount mountFromFloorPlane(const Plane& floor);

struct DepthLabelOptions {
  double fx = 525, fy = 525, cx = 319.5, cy = 239.5;  // PrimeSense defaults (PROVENANCE.md)
  double lowerFraction = 0.45;  // fit the plane on the lower part of the image
  double floorBand_m = 0.025;   // a point this close to the floor's local height above the plane is floor (depth_labels.cpp)
  int sampleStep_px = 4;        // subsampling of the fitting points
  PlaneFitOptions fit;
};

struct DepthLabels {
  bool ok = false;
  std::string error;
  cv::Mat1b label;  // 0 floor, 255 obstacle (also where depth is missing)
  cv::Mat1b valid;  // 255 where the depth was usable (score only these pixels)
  CameraModel camera;  // intrinsics of the options, mount from the plane
  Plane plane;
  int inliers = 0;
  double rms_m = 0;
};

DepthLabels deriveFloorLabels(const cv::Mat1f& depth_m, const DepthLabelOptions& opt);

}  // namespace sightline
