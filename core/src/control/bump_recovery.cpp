#include "sightline/control/bump_recovery.hpp"

#include <algorithm>

namespace sightline {

void BumpRecovery::reset() { phase_ = Phase::Idle; }

void BumpRecovery::enter(Phase p, double now_s) {
  phase_ = p;
  since_s_ = now_s;
}

bool BumpRecovery::update(bool contact, const Twist& lastSent, int turnAwaySign, double now_s, Twist& out) {
  const double backoff_s = s_.backoff_m / std::max(0.01, s_.backoff_mps);
  const double turn_s = s_.turn_rad / std::max(0.05, s_.turn_radps);
  const double in = now_s - since_s_;
  if (now_s < since_s_) since_s_ = now_s;  // clock went back: restart the phase's timer
  switch (phase_) {
    case Phase::Idle:
      if (!contact) return false;
      ++count_;
      dir_ = lastSent.v_mps < -0.01 ? 1.0 : -1.0;
      turn_ = turnAwaySign < 0 ? -1 : 1;
      enter(Phase::Backing, now_s);
      break;
    case Phase::Backing:
      // Back off the distance (or until the timeout if the way back is shut too).
      if (in >= backoff_s || in >= s_.timeout_s) enter(Phase::Turning, now_s);
      break;
    case Phase::Turning:
      if (in >= std::min(turn_s, s_.timeout_s)) enter(Phase::Settling, now_s);
      break;
    case Phase::Settling:
      if (contact) {
        enter(Phase::Backing, now_s);  // still touching: once more
        ++count_;
      } else if (in >= s_.settle_s) {
        phase_ = Phase::Idle;
        return false;
      }
      break;
  }
  switch (phase_) {
    case Phase::Backing: out = {dir_ * s_.backoff_mps, 0.0}; break;
    case Phase::Turning: out = {0.0, turn_ * s_.turn_radps}; break;
    default: out = {}; break;
  }
  return true;
}

std::string BumpRecovery::describe() const {
  switch (phase_) {
    case Phase::Idle: return "idle";
    case Phase::Backing: return "bump: backing off";
    case Phase::Turning: return turn_ > 0 ? "bump: turning away left" : "bump: turning away right";
    case Phase::Settling: return "bump: settling";
  }
  return "";
}

}  // namespace sightline
