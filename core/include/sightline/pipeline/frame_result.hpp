#pragma once
// Everything one frame produced. Immutable once published: the GUI, the CLI,
// the recorder and the tests all consume FrameResultPtr; nothing else crosses
// the thread boundary.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"
#include "sightline/control/clearance.hpp"
#include "sightline/control/force_field.hpp"
#include "sightline/control/planner.hpp"
#include "sightline/mapping/occupancy_grid.hpp"
#include "sightline/perception/segmenter.hpp"

namespace sightline {

struct FrameResult {
  Frame frame;                 // the input frame as captured
  SegmentationResult seg;      // per-detector evidence, fused intensity, obstacle mask, contacts
  OccupancyGrid grid;          // robot-centred bird's-eye map
  ForceResult force;           // Clarke's virtual force (of the current image)
  Twist plannerCommand;        // what the autonomous planner asks for (after its safety governor)
  PlannerOutput planner;       // the chosen planner's command and internals (forces, gaps, sectors)
  ClearanceEnvelope assist;    // assisted mode: free travel of the footprint along a fan of arcs
  double brakeScale = 1.0;     // assisted-mode straight-ahead forward speed factor in [0,1] (display)
  ParamValues params;          // the parameter snapshot this frame was processed with
  std::vector<std::pair<std::string, double>> timings_ms;  // every stage, plus "total"
  std::uint64_t sourceDropped = 0;  // frames the capture stage dropped so far
  double processedAt_s = 0;         // monotonicSeconds() when published

  double timing(const std::string& stage) const {
    for (const auto& [n, ms] : timings_ms)
      if (n == stage) return ms;
    return 0;
  }
};
using FrameResultPtr = std::shared_ptr<const FrameResult>;

}  // namespace sightline
