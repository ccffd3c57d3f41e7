#pragma once
// The simulator as a frame source (common/frame_source.hpp), so that the live
// pipeline can run on simulated frames without depending on the simulator.
#include <memory>
#include <string>

#include "sightline/common/frame_source.hpp"

namespace sightline::sim {

class Simulation;

// Renders the simulation at `fps`, paced in real time. If `stepPhysics`, the
// source also advances the simulation by the elapsed time (when nothing else does).
std::unique_ptr<FrameSource> openSimulatorSource(std::shared_ptr<Simulation> sim, double fps, bool stepPhysics);

// "sim:NAME" (built-in scenario name or JSON scenario file): a new simulation of
// it at 30 frames/s that steps its own physics. nullptr and `error` set when the
// spec does not start with "sim:" or the scenario cannot be loaded.
std::unique_ptr<FrameSource> openSimulatorSpec(const std::string& spec, std::string& error);

}  // namespace sightline::sim
