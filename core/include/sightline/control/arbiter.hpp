#pragma once
// Chooses the command sent to the robot: manual (operator), assisted (operator
// steers, perception brakes), autonomous (planner). Latching e-stop; stops when
// perception or operator input goes stale.
#include <string>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"

namespace sightline {

enum class DriveMode { Manual, Assisted, Autonomous };
const char* toString(DriveMode m);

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

  void setMode(DriveMode m);  // switching modes drops the previous mode's command
  DriveMode mode() const { return mode_; }
  void operatorCommand(const Twist& t, double now_s);
  // Planner output together with the time of the frame it came from; `brakeScale`
  // in [0,1] is what assisted mode multiplies forward speed by.
  void perceptionCommand(const Twist& t, double brakeScale, double frameTime_s);
  void engageEstop();
  void releaseEstop();
  bool estopped() const { return estop_; }
  // Forget all commands (e.g. after a link reconnects): nothing moves until commanded again.
  void forgetCommands();

  ArbiterOutput update(double now_s) const;

 private:
  Limits limits_;
  DriveMode mode_ = DriveMode::Manual;
  bool estop_ = false;
  Twist op_{}, auto_{};
  double opTime_ = -1e9, autoTime_ = -1e9, brake_ = 1.0;
};

}  // namespace sightline
