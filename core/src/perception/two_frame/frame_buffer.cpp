#include "sightline/perception/two_frame/frame_buffer.hpp"

#include <cmath>
#include <stdexcept>

namespace sightline::two_frame {

const char* pairStatusName(PairStatus s) {
  switch (s) {
    case PairStatus::Ok: return "ok";
    case PairStatus::NoOdometry: return "no_odometry";
    case PairStatus::FirstFrame: return "first_frame";
    case PairStatus::Stopped: return "stopped";
    case PairStatus::Turning: return "turning";
    case PairStatus::NoneInBand: return "none_in_band";
    case PairStatus::NoCamera: return "no_camera";
  }
  return "unknown";
}

PairParams PairParams::read(const ParamValues& p, const std::string& prefix) {
  PairParams r;
  r.bufferFrames = p.getInt(prefix + ".buffer_frames");
  r.minBaseline_m = p.get(prefix + ".min_baseline_mm") * 1e-3;
  r.maxBaseline_m = p.get(prefix + ".max_baseline_mm") * 1e-3;
  r.maxHeading_rad = p.get(prefix + ".max_heading_deg") * M_PI / 180.0;
  r.maxAge_s = p.get(prefix + ".max_age_s");
  return r;
}

std::vector<ParamSpec> pairParamSpecs(const std::string& prefix, const std::string& group) {
  return {
      {prefix + ".buffer_frames", "Frames kept", "frames", ParamType::Int, 20, 2, 60, 1,
       "Recent frames kept for pairing (seed 002 sec. III-A step 1: the last 20 images).", group, {}},
      {prefix + ".min_baseline_mm", "Minimum baseline", "mm", ParamType::Double, 50, 0, 500, 5,
       "A reference frame must be at least this far from the current one (seed 002 step 2: d > 50 mm).", group, {}},
      {prefix + ".max_baseline_mm", "Maximum baseline", "mm", ParamType::Double, 100, 5, 1000, 5,
       "A reference frame must be at most this far from the current one (seed 002 step 2: d < 100 mm).", group, {}},
      {prefix + ".max_heading_deg", "Maximum heading change", "deg", ParamType::Double, 5, 0, 45, 0.5,
       "The robot may have turned at most this much between the two frames (seed 002 step 2: |theta| < 5 deg).",
       group, {}},
      {prefix + ".max_age_s", "Maximum frame age", "s", ParamType::Double, 2.0, 0.1, 30, 0.1,
       "Older frames are not paired: odometry is trusted over short intervals only (seed 002 assumption 3).", group,
       {}},
  };
}

void FrameBuffer::setCapacity(int n) {
  if (n < 1) throw std::invalid_argument("FrameBuffer capacity must be at least 1");
  if (n == capacity()) return;
  slots_.assign(static_cast<size_t>(n), BufferedFrame{});
  head_ = 0;
  count_ = 0;
}

const BufferedFrame& FrameBuffer::at(int i) const {
  if (i < 0 || i >= count_) throw std::out_of_range("FrameBuffer::at: index " + std::to_string(i));
  const int n = capacity();
  return slots_[static_cast<size_t>(((head_ - i) % n + n) % n)];
}

void FrameBuffer::push(cv::Mat& image, cv::Mat& gray, const Pose2D& pose, double t_s, std::uint64_t seq) {
  if (slots_.empty()) setCapacity(1);
  const int n = capacity();
  head_ = count_ == 0 ? 0 : (head_ + 1) % n;
  BufferedFrame& s = slots_[static_cast<size_t>(head_)];
  cv::swap(s.image, image);
  cv::swap(s.gray, gray);
  s.pose = pose;
  s.t_s = t_s;
  s.seq = seq;
  if (count_ < n) ++count_;
}

PairSelection FrameBuffer::select(const Pose2D& cur, double t_s, const PairParams& p) const {
  PairSelection best;
  if (count_ == 0) return best;  // FirstFrame
  bool anyTooClose = false, anyTurning = false, anyOther = false;
  const double mid = 0.5 * (p.minBaseline_m + p.maxBaseline_m);
  double bestScore = 1e300;
  for (int i = 0; i < count_; ++i) {
    const BufferedFrame& f = at(i);
    const double d = std::hypot(cur.x_m - f.pose.x_m, cur.y_m - f.pose.y_m);
    const double dth = wrapAngle(cur.theta_rad - f.pose.theta_rad);
    if (t_s - f.t_s > p.maxAge_s) {
      anyOther = true;
      continue;
    }
    if (d < p.minBaseline_m) {
      anyTooClose = true;
      continue;
    }
    if (d > p.maxBaseline_m) {
      anyOther = true;
      continue;
    }
    if (std::abs(dth) >= p.maxHeading_rad) {
      anyTurning = true;
      continue;
    }
    const double score = std::abs(d - mid);
    if (score < bestScore) {
      bestScore = score;
      best = {PairStatus::Ok, i, d, dth};
    }
  }
  if (best.status == PairStatus::Ok) return best;
  if (anyTurning) best.status = PairStatus::Turning;
  else if (anyTooClose && !anyOther) best.status = PairStatus::Stopped;
  else best.status = PairStatus::NoneInBand;
  return best;
}

}  // namespace sightline::two_frame
