#pragma once
// Gamepad → operator command, with no device library and no Qt: the widgets'
// SDL2 poller turns a controller into a GamepadSnapshot (axes in [-1, 1],
// buttons pressed or not) and GamepadTeleop turns snapshots into the same
// operator commands the keyboard sends.
//
// Safety (DESIGN.md "Watchdog and deadman live in the arbiter"): the arbiter
// still stops on stale input; this layer adds what only the input knows —
//  * nothing drives unless the deadman button is held; releasing it sends one
//    zero command at once (the stop does not wait for the 0.5 s stale guard);
//  * unplugging the device while driving sends one zero command at once;
//  * the e-stop button only engages the e-stop (releasing it is a deliberate
//    act at the workbench); after any e-stop the deadman must be let go and
//    pressed again before the sticks count (the arbiter's deadman re-arm).
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sightline/common/types.hpp"

namespace sightline {

// Indices follow SDL's game-controller layout (SDL_GameControllerAxis /
// SDL_GameControllerButton) for mapped controllers, and the raw joystick
// indices for devices SDL has no mapping for.
struct GamepadMapping {
  int forwardAxis = 1;        // left stick Y
  bool invertForward = true;  // SDL reports stick-up as negative
  int turnAxis = 0;           // left stick X
  bool invertTurn = true;     // stick-left is negative in SDL; left is +ω (CCW)
  double deadzone = 0.12;     // fraction of full deflection read as zero, [0, 0.9]
  double expo = 0.35;         // 0 = linear, 1 = cubic (fine control near centre), [0, 1]
  double maxV_mps = 0.3;      // full forward deflection, (0, 2]; the keyboard's speed
  double maxW_radps = 1.2;    // full turn deflection, (0, 6]
  int deadmanButton = 9;      // left shoulder
  int estopButton = 1;        // B / circle
  bool operator==(const GamepadMapping &) const = default;
};

// Every field checked; an empty string when valid, else a message naming the
// field.
std::string validate(const GamepadMapping &m);

// {"format":"sightline-gamepad","version":1, <fields>}.
nlohmann::json toJson(const GamepadMapping &m);
// Missing fields keep the defaults; a wrong type, an out-of-range value or an
// unknown field is an error naming it, and `out` is left unchanged.
std::string fromJson(const nlohmann::json &j, GamepadMapping &out);

// Deadzone, then expo: |x| ≤ dz → 0; else u = (|x| − dz)/(1 − dz) rescaled so
// output is continuous at the deadzone edge and reaches 1 at full deflection,
// then y = sign(x)·((1 − e)·u + e·u³). Non-finite input reads as 0.
double shapeAxis(double raw, double deadzone, double expo);

struct GamepadSnapshot {
  std::vector<double> axes;   // each in [-1, 1]
  std::vector<bool> buttons;  // pressed
  double axis(int i) const;   // 0 for an index the device lacks
  bool button(int i) const;   // false for an index the device lacks
};

// The command the sticks ask for (ignores the deadman).
Twist gamepadTwist(const GamepadMapping &m, const GamepadSnapshot &s);

class GamepadTeleop {
 public:
  struct Output {
    std::optional<Twist> command;  // send this operator command now (nullopt = send nothing)
    bool estop = false;            // the e-stop button was pressed (rising edge)
  };

  explicit GamepadTeleop(GamepadMapping m = {}) : map_(m) {}
  void setMapping(const GamepadMapping &m) { map_ = m; }
  const GamepadMapping &mapping() const { return map_; }

  // One poll of the device at `now_s`. While the deadman is held the command
  // is sent whenever it changes and at least every `resend_s` (the arbiter's
  // stale guard needs a steady stream); on deadman release one zero is sent.
  Output update(const GamepadSnapshot &s, double now_s);
  // The device went away: one zero if it was driving.
  Output disconnected();
  // An e-stop from anywhere (keyboard, toolbar, this pad): stop sending; the
  // deadman must be released and pressed again before the sticks count.
  // Returns a zero command to send if this pad was driving.
  Output estopEngaged();
  bool driving() const { return driving_; }
  bool awaitingDeadmanRelease() const { return locked_; }
  void setResendPeriod(double s) { resend_s_ = s; }

 private:
  GamepadMapping map_;
  bool driving_ = false;  // deadman held and live: commands are being sent
  bool locked_ = false;   // after an e-stop: deadman held, must be released first
  bool estopWasDown_ = false;
  Twist last_{};
  double lastSent_s_ = -1e9;
  double resend_s_ = 0.05;
};

}  // namespace sightline
