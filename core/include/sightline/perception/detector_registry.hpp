#pragma once
// Every obstacle detector is declared once here: name, label, seed, its
// parameters, enable key, fusion weight, what it needs and a factory. The
// segmenter, fusion, the parameter table, the report, the GUI's selector and
// the comparison figure all iterate over detectorRegistry().
//
// Adding a detector: one new source file with the Detector subclass and its
// params(), and one line in the list in core/src/perception/detector_registry.cpp.
// (An explicit list rather than static registrars: objects of a static library
// that nothing references are dropped by the linker.)
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sightline/perception/detector.hpp"

namespace sightline {

struct DetectorNeeds {
  bool previousFrame = false;  // reads DetectorInput::previous / previousGray
  bool odometry = false;       // reads DetectorInput::odomPose / previousOdomPose
  bool groundModel = false;    // reads DetectorInput::ground (floor geometry)
  bool colourModel = false;    // takes an offline floor colour model (setFloorModel)
};

struct DetectorInfo {
  std::string name;   // stable id and parameter prefix: "colour" -> "colour.*"
  std::string label;  // for people: "Colour floor model"
  std::string seed;   // where the method comes from: "seed 003 (Clarke) ch. 5"
  // The detector's parameters ("<name>.*"), including the enable key; their
  // group is the detector's group box in the parameter panel.
  std::function<std::vector<ParamSpec>()> params;
  double defaultWeight = 0.5;  // default of the fusion weight weightKey()
  std::string weightHelp;      // tooltip of the weight (defaults to a generic one)
  DetectorNeeds needs;
  std::function<std::unique_ptr<Detector>()> make;

  std::string enableKey() const { return name + ".enabled"; }
  std::string weightKey() const { return "fusion.w_" + name; }
  // The fusion-weight parameter (group "Fusion (Clarke ch. 8)").
  ParamSpec weightSpec() const;
};

// The registered detectors in fusion order (built-ins first).
const std::vector<DetectorInfo>& detectorRegistry();
// nullptr if no detector has that name.
const DetectorInfo* findDetector(const std::string& name);
// Adds a detector at run time (tests, plug-ins). Throws std::invalid_argument
// for an empty name, a missing factory or params, or a name already taken.
// Register before building the parameter table (perceptionParams(),
// builtinParamTable()) for its keys to be in it; segmenters pick it up on
// their next frame. Not thread-safe: register before frames flow.
void registerDetector(DetectorInfo info);
// Removes a detector added by registerDetector (built-ins cannot be removed);
// false if there is none of that name.
bool unregisterDetector(const std::string& name);
// Changes whenever the registry does (segmenters rebuild their detectors).
std::uint64_t detectorRegistryGeneration();

}  // namespace sightline
