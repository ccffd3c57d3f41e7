#pragma once
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace sightline {

// Planar pose in a fixed (world or odometry) frame; theta counter-clockwise.
struct Pose2D {
  double x_m = 0, y_m = 0, theta_rad = 0;
  bool operator==(const Pose2D&) const = default;
};

// Body-frame velocity command / measurement: forward speed and turn rate (CCW +).
struct Twist {
  double v_mps = 0, w_radps = 0;
  bool operator==(const Twist&) const = default;
};

struct Odometry {
  double t_s = 0;  // steady-clock seconds (see monotonicSeconds)
  Pose2D pose;
  Twist twist;
};

// One captured image. `image` is BGR 8UC3.
struct Frame {
  cv::Mat image;
  double t_s = 0;          // capture time, steady-clock seconds
  std::uint64_t seq = 0;   // source sequence number (gaps = frames the source dropped)
  std::optional<Pose2D> odomPose;  // odometry at capture, if known
  std::string name;        // file stem for folder sources, "" otherwise
};

inline double wrapAngle(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  return a - M_PI;
}

// Seconds on the steady clock; all timestamps in Sightline use it.
double monotonicSeconds();

}  // namespace sightline
