#pragma once
// A detector turns a frame (and, where it needs one, the previous frame) into
// obstacle evidence: a float map in [0,1] of the frame's size (1 = obstacle).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"
#include "sightline/geometry/ground_model.hpp"

namespace sightline {

struct DetectorInput {
  const Frame* frame = nullptr;          // current frame (BGR)
  const cv::Mat* gray = nullptr;         // current frame as 8-bit grey
  const Frame* previous = nullptr;       // previous frame or nullptr
  const cv::Mat* previousGray = nullptr; // previous grey or nullptr
  const AnalyticGroundModel* ground = nullptr;
  const cv::Mat* floorVisible = nullptr; // 8U, 255 where the pixel sees the floor (below horizon)
  const ParamValues* params = nullptr;
};

struct Evidence {
  cv::Mat1f map;  // [0,1], frame size
  std::map<std::string, double> diagnostics;
};

class Detector {
 public:
  virtual ~Detector() = default;
  virtual std::string name() const = 0;  // stable id: "colour", "edge", "temporal", ...
  virtual void detect(const DetectorInput& in, Evidence& out) = 0;
  virtual void reset() {}
};

}  // namespace sightline
