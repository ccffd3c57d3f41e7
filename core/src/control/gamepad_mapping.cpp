#include "sightline/control/gamepad_mapping.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

namespace sightline {

namespace {
constexpr const char *kFormat = "sightline-gamepad";
constexpr int kVersion = 1;
constexpr int kMaxIndex = 63;  // SDL reports far fewer; anything above is a typo

std::string checkIndex(const char *name, int v) {
  if (v < 0 || v > kMaxIndex)
    return std::string(name) + ": index " + std::to_string(v) + " is outside 0.." + std::to_string(kMaxIndex);
  return {};
}
std::string checkRange(const char *name, double v, double lo, double hi, bool openLow = false) {
  const bool ok = std::isfinite(v) && (openLow ? v > lo : v >= lo) && v <= hi;
  if (ok) return {};
  return std::string(name) + ": " + (std::isfinite(v) ? std::to_string(v) : std::string("not a number")) +
         " is outside " + (openLow ? "(" : "[") + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}
}  // namespace

std::string validate(const GamepadMapping &m) {
  for (const std::string &e :
       {checkIndex("forwardAxis", m.forwardAxis), checkIndex("turnAxis", m.turnAxis),
        checkIndex("deadmanButton", m.deadmanButton), checkIndex("estopButton", m.estopButton),
        checkRange("deadzone", m.deadzone, 0.0, 0.9), checkRange("expo", m.expo, 0.0, 1.0),
        checkRange("maxV_mps", m.maxV_mps, 0.0, 2.0, true), checkRange("maxW_radps", m.maxW_radps, 0.0, 6.0, true)})
    if (!e.empty()) return "gamepad mapping: " + e;
  if (m.forwardAxis == m.turnAxis)
    return "gamepad mapping: forwardAxis and turnAxis are both axis " + std::to_string(m.turnAxis);
  if (m.deadmanButton == m.estopButton)
    return "gamepad mapping: deadmanButton and estopButton are both button " + std::to_string(m.estopButton);
  return {};
}

nlohmann::json toJson(const GamepadMapping &m) {
  return {{"format", kFormat},
          {"version", kVersion},
          {"forwardAxis", m.forwardAxis},
          {"invertForward", m.invertForward},
          {"turnAxis", m.turnAxis},
          {"invertTurn", m.invertTurn},
          {"deadzone", m.deadzone},
          {"expo", m.expo},
          {"maxV_mps", m.maxV_mps},
          {"maxW_radps", m.maxW_radps},
          {"deadmanButton", m.deadmanButton},
          {"estopButton", m.estopButton}};
}

std::string fromJson(const nlohmann::json &j, GamepadMapping &out) {
  if (!j.is_object()) return "gamepad mapping: expected a JSON object";
  if (j.contains("format") && j["format"] != kFormat)
    return "gamepad mapping: format is " + j["format"].dump() + ", expected \"" + kFormat + "\"";
  if (j.contains("version") && (!j["version"].is_number_integer() || j["version"].get<int>() > kVersion))
    return "gamepad mapping: version " + j["version"].dump() + " is not supported (this build reads up to " +
           std::to_string(kVersion) + ")";
  GamepadMapping m = out;
  const std::set<std::string> known = {"format",   "version",    "forwardAxis",   "invertForward",
                                       "turnAxis", "invertTurn", "deadzone",      "expo",
                                       "maxV_mps", "maxW_radps", "deadmanButton", "estopButton"};
  for (const auto &[key, value] : j.items()) {
    if (!known.count(key)) return "gamepad mapping: unknown field '" + key + "'";
    const auto wrong = [&](const char *what) {
      return "gamepad mapping: " + key + " must be " + what + ", got " + value.dump();
    };
    if (key == "format" || key == "version") continue;
    if (key == "invertForward" || key == "invertTurn") {
      if (!value.is_boolean()) return wrong("true or false");
      (key == "invertForward" ? m.invertForward : m.invertTurn) = value.get<bool>();
    } else if (key == "forwardAxis" || key == "turnAxis" || key == "deadmanButton" || key == "estopButton") {
      if (!value.is_number_integer()) return wrong("an integer index");
      const int v = value.get<int>();
      if (key == "forwardAxis")
        m.forwardAxis = v;
      else if (key == "turnAxis")
        m.turnAxis = v;
      else if (key == "deadmanButton")
        m.deadmanButton = v;
      else
        m.estopButton = v;
    } else {
      if (!value.is_number()) return wrong("a number");
      const double v = value.get<double>();
      if (key == "deadzone")
        m.deadzone = v;
      else if (key == "expo")
        m.expo = v;
      else if (key == "maxV_mps")
        m.maxV_mps = v;
      else
        m.maxW_radps = v;
    }
  }
  if (std::string e = validate(m); !e.empty()) return e;
  out = m;
  return {};
}

double shapeAxis(double raw, double deadzone, double expo) {
  if (!std::isfinite(raw)) return 0.0;
  const double x = std::clamp(raw, -1.0, 1.0);
  const double dz = std::clamp(std::isfinite(deadzone) ? deadzone : 0.0, 0.0, 0.99);
  const double e = std::clamp(std::isfinite(expo) ? expo : 0.0, 0.0, 1.0);
  const double a = std::abs(x);
  if (a <= dz) return 0.0;
  const double u = (a - dz) / (1.0 - dz);
  return std::copysign((1.0 - e) * u + e * u * u * u, x);
}

double GamepadSnapshot::axis(int i) const {
  return i >= 0 && i < static_cast<int>(axes.size()) ? axes[static_cast<std::size_t>(i)] : 0.0;
}
bool GamepadSnapshot::button(int i) const {
  return i >= 0 && i < static_cast<int>(buttons.size()) && buttons[static_cast<std::size_t>(i)];
}

Twist gamepadTwist(const GamepadMapping &m, const GamepadSnapshot &s) {
  const double f = shapeAxis(s.axis(m.forwardAxis), m.deadzone, m.expo) * (m.invertForward ? -1.0 : 1.0);
  const double t = shapeAxis(s.axis(m.turnAxis), m.deadzone, m.expo) * (m.invertTurn ? -1.0 : 1.0);
  Twist out{f * m.maxV_mps, t * m.maxW_radps};
  // -0.0 compares equal to 0 but reads oddly in logs and CSVs.
  if (out.v_mps == 0.0) out.v_mps = 0.0;
  if (out.w_radps == 0.0) out.w_radps = 0.0;
  return out;
}

GamepadTeleop::Output GamepadTeleop::update(const GamepadSnapshot &s, double now_s) {
  Output out;
  const bool estopDown = s.button(map_.estopButton);
  if (estopDown && !estopWasDown_) {
    out.estop = true;
    out.command = estopEngaged().command;
  }
  estopWasDown_ = estopDown;
  const bool deadman = s.button(map_.deadmanButton);
  if (!deadman) {
    locked_ = false;  // let go: the next press is live again
    if (driving_) {
      driving_ = false;
      last_ = {};
      out.command = Twist{};  // stop at once, don't wait for the arbiter's stale guard
    }
    return out;
  }
  if (locked_ || out.estop) return out;
  const Twist t = gamepadTwist(map_, s);
  if (!driving_ || t != last_ || now_s - lastSent_s_ >= resend_s_) {
    driving_ = true;
    last_ = t;
    lastSent_s_ = now_s;
    out.command = t;
  }
  return out;
}

GamepadTeleop::Output GamepadTeleop::disconnected() {
  Output out;
  if (driving_) out.command = Twist{};
  driving_ = false;
  locked_ = false;
  estopWasDown_ = false;
  last_ = {};
  return out;
}

GamepadTeleop::Output GamepadTeleop::estopEngaged() {
  Output out;
  if (driving_) out.command = Twist{};
  driving_ = false;
  locked_ = true;  // cleared by the first snapshot with the deadman up
  last_ = {};
  return out;
}

}  // namespace sightline
