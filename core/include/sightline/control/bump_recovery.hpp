#pragma once
// After a bump or a wheel stall reported over the link, the robot must not keep
// pushing: back off, turn away, then give control back. A small deterministic
// state machine driven by the control loop's clock, with a timeout on each phase.
#include <string>

#include "sightline/common/types.hpp"

namespace sightline {

struct RecoverySettings {
  double backoff_mps = 0.12;   // reverse speed
  double backoff_m = 0.10;     // distance backed off (time = distance / speed)
  double turn_radps = 1.0;
  double turn_rad = 1.2;       // angle turned away (time = angle / rate)
  double settle_s = 0.3;       // flags must stay clear this long before re-arming
  double timeout_s = 4.0;      // a phase that cannot finish ends here
};

class BumpRecovery {
 public:
  enum class Phase { Idle, Backing, Turning, Settling };
  explicit BumpRecovery(RecoverySettings s = {}) : s_(s) {}
  void setSettings(const RecoverySettings& s) { s_ = s; }

  // One control tick. `contact`: the link's bumped || stalled. `lastSent`: the
  // command sent on the previous tick (which way the robot was pushing).
  // `turnAwaySign`: +1 turn left, -1 right (the side the map says is freer).
  // Returns true while recovering; `out` is then the command to send.
  bool update(bool contact, const Twist& lastSent, int turnAwaySign, double now_s, Twist& out);
  void reset();
  Phase phase() const { return phase_; }
  int recoveries() const { return count_; }
  std::string describe() const;

 private:
  void enter(Phase p, double now_s);
  RecoverySettings s_;
  Phase phase_ = Phase::Idle;
  double since_s_ = 0;
  double dir_ = -1;   // -1: back off (was pushing forward), +1: pull forward (was reversing)
  int turn_ = 1;
  int count_ = 0;
};

}  // namespace sightline
