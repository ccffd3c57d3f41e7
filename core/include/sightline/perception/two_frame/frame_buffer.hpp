#pragma once
// The recent-frame buffer of seed 002 §III-A step 1 ("save the last 20
// images") and the pair selection of step 2: a reference frame whose robot
// pose is between 50 and 100 mm from the current one with |dtheta| < 5 deg.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"

namespace sightline::two_frame {

// Why a pair was (not) found. Every status but Ok means neutral evidence.
enum class PairStatus {
  Ok = 0,
  NoOdometry = 1,   // the current frame has no odometry pose
  FirstFrame = 2,   // nothing buffered yet (start-up, after a reset)
  Stopped = 3,      // every buffered frame is closer than the minimum baseline
  Turning = 4,      // frames in the baseline band exist but all turned too much
  NoneInBand = 5,   // buffered frames are too far or too old, none in the band
  NoCamera = 6,     // no camera model in the input
};
const char* pairStatusName(PairStatus s);

struct PairParams {
  int bufferFrames = 20;            // seed 002 step 1
  double minBaseline_m = 0.050;     // seed 002 step 2
  double maxBaseline_m = 0.100;
  double maxHeading_rad = 5.0 * M_PI / 180.0;
  double maxAge_s = 2.0;            // seed 002 assumption 3: odometry good over ~1 s
  // Reads "<prefix>.buffer_frames", ".min_baseline_mm", ".max_baseline_mm",
  // ".max_heading_deg", ".max_age_s".
  static PairParams read(const ParamValues& p, const std::string& prefix);
};

// Parameter specs of the pair selection for a detector whose keys start with
// `prefix` (each two-frame detector keeps its own buffer, so its own keys).
std::vector<ParamSpec> pairParamSpecs(const std::string& prefix, const std::string& group);

struct BufferedFrame {
  cv::Mat image;  // detector's working image (e.g. undistorted BGR)
  cv::Mat gray;   // the same as 8-bit grey
  Pose2D pose;
  double t_s = 0;
  std::uint64_t seq = 0;
};

struct PairSelection {
  PairStatus status = PairStatus::FirstFrame;
  int index = -1;  // into FrameBuffer::at (0 = newest); -1 unless Ok
  double baseline_m = 0, dtheta_rad = 0;
};

// Fixed ring of slots; push swaps the caller's Mats into the oldest slot so the
// steady state neither copies nor allocates.
class FrameBuffer {
 public:
  void setCapacity(int n);  // clears if the capacity changes
  int capacity() const { return static_cast<int>(slots_.size()); }
  int size() const { return count_; }
  const BufferedFrame& at(int i) const;  // 0 = newest, size()-1 = oldest
  // Swaps `image`/`gray` with the oldest slot's Mats (the caller gets old
  // buffers back to reuse) and records the pose.
  void push(cv::Mat& image, cv::Mat& gray, const Pose2D& pose, double t_s, std::uint64_t seq);
  void clear() { count_ = 0; }
  // The buffered frame whose baseline to `cur` is in [min, max] and heading
  // change below the maximum, closest to the middle of the band; the status
  // says why there is none. Frames older than maxAge_s before t_s are ignored.
  PairSelection select(const Pose2D& cur, double t_s, const PairParams& p) const;

 private:
  std::vector<BufferedFrame> slots_;
  int head_ = 0;  // slot of the newest frame
  int count_ = 0;
};

}  // namespace sightline::two_frame
