#include "sightline/control/arbiter.hpp"

#include <algorithm>
#include <cmath>

namespace sightline {

const char* toString(DriveMode m) {
  switch (m) {
    case DriveMode::Manual: return "manual";
    case DriveMode::Assisted: return "assisted";
    case DriveMode::Autonomous: return "autonomous";
  }
  return "unknown";
}

const char* toString(EstopState s) {
  switch (s) {
    case EstopState::Off: return "off";
    case EstopState::Engaged: return "engaged";
    case EstopState::Rearming: return "re-arming";
  }
  return "unknown";
}

namespace {
constexpr double kNever = -1e9;
bool finite(const Twist& t) { return std::isfinite(t.v_mps) && std::isfinite(t.w_radps); }
// Age of an input; a timestamp from the future (clock skew) counts as fresh.
bool stale(double now, double at, double limit) { return at <= kNever || now - at > limit; }
}  // namespace

Arbiter::Arbiter(Limits limits) : limits_(limits) {}

void Arbiter::setMode(DriveMode m) {
  if (m == DriveMode::Autonomous && !autoArmed_ && estop_ == EstopState::Off) {
    autoArmed_ = true;  // the deliberate re-selection after an e-stop (selecting during one does not count)
    auto_ = {};
    autoTime_ = kNever;  // only a frame after this moment drives
  }
  if (m == mode_) return;
  mode_ = m;
  forgetCommands();  // the old mode's command must not carry over into the new one
}

void Arbiter::operatorCommand(const Twist& t, double now_s) {
  if (!finite(t) || !std::isfinite(now_s)) return;  // bad input is ignored; it goes stale
  op_ = t;
  opTime_ = now_s;
  if (estop_ == EstopState::Rearming && t == Twist{}) estop_ = EstopState::Off;  // the deadman let go
}

void Arbiter::perceptionCommand(const Twist& t, double brakeScale, double frameTime_s) {
  if (!finite(t) || !std::isfinite(frameTime_s)) return;
  auto_ = t;
  brake_ = std::isfinite(brakeScale) ? std::clamp(brakeScale, 0.0, 1.0) : 0.0;
  autoTime_ = frameTime_s;
  envelope_ = {};
}

void Arbiter::perceptionCommand(const Twist& t, const ClearanceEnvelope& envelope, double frameTime_s) {
  if (!finite(t) || !std::isfinite(frameTime_s)) return;
  auto_ = t;
  brake_ = 1.0;
  envelope_ = envelope;
  autoTime_ = frameTime_s;
}

void Arbiter::engageEstop() {
  estop_ = EstopState::Engaged;
  autoArmed_ = false;
}

EstopState Arbiter::releaseEstop() {
  if (estop_ != EstopState::Engaged) return estop_;
  // Only a zero input re-arms: a fresh non-zero command means a key is still held.
  const bool held = opTime_ > kNever && op_ != Twist{};
  estop_ = held ? EstopState::Rearming : EstopState::Off;
  return estop_;
}

void Arbiter::forgetCommands() {
  op_ = auto_ = {};
  opTime_ = autoTime_ = kNever;
  brake_ = 1.0;
  envelope_ = {};
}

ArbiterOutput Arbiter::update(double now_s) {
  ArbiterOutput out;
  if (estop_ == EstopState::Engaged) {
    out.reason = "e-stop";
    return out;
  }
  const bool opStale = stale(now_s, opTime_, limits_.operatorStale_s);
  if (estop_ == EstopState::Rearming) {
    if (!opStale) {
      out.reason = "e-stop released: let go of the drive input to re-arm";
      return out;
    }
    estop_ = EstopState::Off;  // the input went quiet: nothing is held any more
  }
  const bool autoStale = stale(now_s, autoTime_, limits_.perceptionStale_s);
  Twist cmd;
  switch (mode_) {
    case DriveMode::Manual:
      if (opStale) {
        out.reason = opTime_ <= kNever ? "no operator command" : "operator input stale";
        return out;
      }
      cmd = op_;
      out.reason = "manual";
      break;
    case DriveMode::Autonomous:
      if (!autoArmed_) {
        out.reason = "autonomous paused after e-stop: select autonomous again";
        return out;
      }
      if (autoStale) {
        out.reason = autoTime_ <= kNever ? "no perception command" : "perception stale";
        return out;
      }
      cmd = auto_;
      out.reason = "autonomous";
      break;
    case DriveMode::Assisted:
      if (opStale) {
        out.reason = opTime_ <= kNever ? "no operator command" : "operator input stale";
        return out;
      }
      if (autoStale) {
        out.reason = autoTime_ <= kNever ? "no perception command" : "perception stale";
        return out;
      }
      cmd = op_;
      if (envelope_.valid) {
        // Whatever the operator commands, the footprint does not run into what
        // the map holds: speed limited by time to contact along the arc.
        cmd = envelope_.limit(op_);
        out.reason = cmd != op_ ? "assisted (braking)" : "assisted";
      } else {
        // Without an envelope: the frame's straight-ahead brake factor on forward motion only.
        if (cmd.v_mps > 0) cmd.v_mps *= brake_;
        out.reason = brake_ < 1.0 && op_.v_mps > 0 ? "assisted (braking)" : "assisted";
      }
      break;
  }
  out.command.v_mps = std::clamp(cmd.v_mps, -limits_.maxV_mps, limits_.maxV_mps);
  out.command.w_radps = std::clamp(cmd.w_radps, -limits_.maxW_radps, limits_.maxW_radps);
  return out;
}

}  // namespace sightline
