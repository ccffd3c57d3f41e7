// Built-in scenarios (embedded JSON resources), generated scenarios and loading.
#include "sightline/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "sim/builtin_scenarios.hpp"
#include "sim/json_reader.hpp"

namespace sightline::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

const char* embeddedJson(const std::string& name) {
  for (std::size_t i = 0; i < detail::kEmbeddedScenarioCount; ++i)
    if (name == detail::kEmbeddedScenarios[i].name) return detail::kEmbeddedScenarios[i].json;
  return nullptr;
}

// The built-ins are compiled in and checked by the unit tests, so a failure
// here is a build defect: it says which resource is broken.
Scenario parseEmbedded(const std::string& name) {
  const char* text = embeddedJson(name);
  if (!text) throw std::logic_error("built-in scenario '" + name + "' is not embedded");
  std::string err;
  auto s = parseScenarioJson(text, err);
  if (!s) throw std::logic_error("built-in scenario resource " + name + ".json: " + err);
  return *s;
}

// "prefix:ARG" → ARG, or nullopt when `text` does not start with the prefix.
std::optional<std::string> argumentOf(const std::string& text, const std::string& prefix) {
  if (text.rfind(prefix, 0) != 0) return std::nullopt;
  return text.substr(prefix.size());
}

std::optional<Scenario> loadGenerated(const std::string& nameOrPath, std::string& error, bool& matched) {
  matched = true;
  if (const auto arg = argumentOf(nameOrPath, "ranging:")) {
    char* end = nullptr;
    const double d = std::strtod(arg->c_str(), &end);
    if (arg->empty() || *end != '\0' || !(d >= 0.05 && d <= 3.0)) {
      error = "ranging:<distance_m> needs a distance in metres between 0.05 and 3, got '" + *arg + "'";
      return std::nullopt;
    }
    return rangingScenario(d);
  }
  if (const auto arg = argumentOf(nameOrPath, "random:")) {
    const bool digits = !arg->empty() && arg->size() <= 19 &&
                        std::all_of(arg->begin(), arg->end(), [](char c) { return c >= '0' && c <= '9'; });
    if (!digits) {
      error = "random:<seed> needs a whole number seed (0..9999999999999999999), got '" + *arg + "'";
      return std::nullopt;
    }
    return randomScenario(std::strtoull(arg->c_str(), nullptr, 10));
  }
  matched = false;
  return std::nullopt;
}

}  // namespace

const char* floorTextureName(FloorTexture t) {
  switch (t) {
    case FloorTexture::Plain: return "plain";
    case FloorTexture::Tiles: return "tiles";
    case FloorTexture::Carpet: return "carpet";
    case FloorTexture::Checker: return "checker";
    case FloorTexture::Pattern: return "pattern";
  }
  return "plain";
}

const char* moverShapeName(MoverShape s) {
  switch (s) {
    case MoverShape::Ball: return "ball";
    case MoverShape::Cylinder: return "cylinder";
    case MoverShape::Box: return "box";
    case MoverShape::Person: return "person";
  }
  return "ball";
}

CameraModel defaultSimCamera() {
  Mount m;
  m.height_m = 0.20;
  m.pitch_deg = 22.0;
  m.x_m = 0.08;
  CameraModel c = CameraModel::withFov(640, 480, 70.0, m);
  c.name = "sightline_sim";
  c.dist = {-0.05, 0.0, 0.0, 0.0, 0.0};
  return c;
}

// The room, camera and robot are the resource ranging.json; the five balls
// depend on the distance, which a JSON file cannot express, so they are placed here.
Scenario rangingScenario(double distance_m) {
  Scenario s = parseEmbedded("ranging");
  std::ostringstream d;
  d << "Clarke's ranging experiment (seed 003 sec. 9.1): five orange balls at -60..60 deg, " << distance_m * 1000
    << " mm from the camera, on carpet.";
  s.description = d.str();
  const Mount& m = s.camera.mount;
  const cv::Vec3f orange = detail::rgb(1.0, 0.45, 0.05);
  std::vector<Ball> balls;
  for (double b : {-60.0, -30.0, 0.0, 30.0, 60.0})
    balls.push_back({{m.x_m + distance_m * std::cos(b * kDeg), m.y_m + distance_m * std::sin(b * kDeg)}, 0.02, orange});
  s.world.balls.insert(s.world.balls.begin(), balls.begin(), balls.end());
  return s;
}

std::vector<std::string> perceptionScenarioNames() {
  return {"corridor", "office", "arena", "shadows", "camouflage", "carpet", "table-legs", "cable", "wall-close",
          "dim", "ranging"};
}

std::vector<std::string> closedLoopScenarioNames() {
  return {"doorways", "dead-end", "chair-legs", "low-clutter", "camouflage-room", "dim-clutter", "ball-crossing",
          "walker"};
}

std::vector<std::string> builtinScenarioNames() {
  std::vector<std::string> all = perceptionScenarioNames();
  for (auto& n : closedLoopScenarioNames()) all.push_back(std::move(n));
  return all;
}

std::optional<Scenario> builtinScenario(const std::string& name) {
  if (name == "ranging") return rangingScenario(0.30);
  const auto names = builtinScenarioNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) return std::nullopt;
  return parseEmbedded(name);
}

std::optional<Scenario> loadScenario(const std::string& nameOrPath, std::string& error) {
  if (auto s = builtinScenario(nameOrPath)) {
    error.clear();
    return s;
  }
  bool generated = false;
  if (auto s = loadGenerated(nameOrPath, error, generated); generated) {
    if (s) error.clear();
    return s;
  }
  std::ifstream in(nameOrPath);
  if (!in) {
    std::string names;
    for (const auto& n : builtinScenarioNames()) names += (names.empty() ? "" : ", ") + n;
    error = "'" + nameOrPath + "' is neither a built-in scenario (" + names +
            ", ranging:<distance_m>, random:<seed>) nor a readable file";
    return std::nullopt;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  auto s = parseScenarioJson(ss.str(), error);
  if (!s) error = nameOrPath + ": " + error;
  return s;
}

}  // namespace sightline::sim
