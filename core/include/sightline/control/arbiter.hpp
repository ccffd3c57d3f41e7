#pragma once
// Chooses the command sent to the robot: manual (operator), assisted (operator
// steers, perception brakes), autonomous (planner). Latching e-stop; stops when
// perception or operator input goes stale.
//
// Leaving an e-stop is two deliberate steps: release re-arms only once the
// operator's drive input has returned to zero (deadman re-arm: a key still
// held when the e-stop is released does not drive off), and autonomous
// motion never resumes by itself — autonomous mode must be selected again.
#include <string>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"
#include "sightline/control/clearance.hpp"

namespace sightline {

enum class DriveMode { Manual, Assisted, Autonomous };
const char* toString(DriveMode m);

// Off; Engaged (latched); Rearming (released, waiting for zero drive input).
enum class EstopState { Off, Engaged, Rearming };
const char* toString(EstopState s);

struct ArbiterOutput {
  Twist command;
  std::string reason;  // "manual", "autonomous", "e-stop", "operator input stale", ...
};

struct ArbiterLimits {
  double maxV_mps = 0.5, maxW_radps = 1.5;
  double operatorStale_s = 0.5, perceptionStale_s = 0.5;
};

class Arbiter {
 public:
  using Limits = ArbiterLimits;
  explicit Arbiter(Limits limits = {});
  void setLimits(const Limits& l) { limits_ = l; }
  const Limits& limits() const { return limits_; }

  // Switching modes drops the previous mode's command. Selecting autonomous
  // (again, even if already in it) once the e-stop is off arms it after an e-stop.
  void setMode(DriveMode m);
  DriveMode mode() const { return mode_; }
  void operatorCommand(const Twist& t, double now_s);
  // Planner output together with the time of the frame it came from; `brakeScale`
  // in [0,1] is what assisted mode multiplies forward speed by.
  void perceptionCommand(const Twist& t, double brakeScale, double frameTime_s);
  // Same, with the frame's clearance envelope: assisted mode then limits the
  // operator's speed along the commanded arc by time to contact (turning in
  // place stays allowed while the footprint is clear).
  void perceptionCommand(const Twist& t, const ClearanceEnvelope& envelope, double frameTime_s);
  void engageEstop();
  // Released at once if the drive input is zero (or stale), else Rearming until it is.
  EstopState releaseEstop();
  bool estopped() const { return estop_ == EstopState::Engaged; }
  EstopState estopState() const { return estop_; }
  // False after an e-stop until autonomous mode is selected again.
  bool autonomousArmed() const { return autoArmed_; }
  // Forget all commands (e.g. after a link reconnects): nothing moves until commanded again.
  void forgetCommands();

  // Not const: a stale (released) drive input completes a pending re-arm.
  ArbiterOutput update(double now_s);

 private:
  Limits limits_;
  DriveMode mode_ = DriveMode::Manual;
  EstopState estop_ = EstopState::Off;
  bool autoArmed_ = true;
  Twist op_{}, auto_{};
  double opTime_ = -1e9, autoTime_ = -1e9, brake_ = 1.0;
  ClearanceEnvelope envelope_;
};

}  // namespace sightline
