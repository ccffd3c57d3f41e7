#pragma once
// A bounded history of timestamped odometry, interpolated to a frame's time
// so two-frame methods and the map can use the pose at capture.
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

#include "sightline/common/types.hpp"

namespace sightline::robot {

class OdometryBuffer {
 public:
  explicit OdometryBuffer(std::size_t capacity = 512, double maxExtrapolation_s = 0.1)
      : cap_(capacity ? capacity : 1), maxExtra_(maxExtrapolation_s) {}
  // Samples must come in time order; an older or duplicate sample is ignored.
  // Returns whether it was stored.
  bool push(const Odometry& o);
  // Odometry at `t_s`: linear between the neighbouring samples (heading along
  // the shorter arc); beyond either end up to maxExtrapolation_s the end
  // sample is extrapolated with its velocity; nullopt farther away or if empty.
  std::optional<Odometry> at(double t_s) const;
  std::size_t size() const;
  void clear();

 private:
  mutable std::mutex m_;
  std::deque<Odometry> d_;
  std::size_t cap_;
  double maxExtra_;
};

}  // namespace sightline::robot
