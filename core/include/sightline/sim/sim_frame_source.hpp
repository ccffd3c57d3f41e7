#pragma once
// The simulator as a FrameSource: renders the simulation from the robot's
// camera. Frames carry the simulated odometry pose and simulation time.
#include <memory>
#include <string>

#include "sightline/common/frame_source.hpp"
#include "sightline/sim/simulation.hpp"

namespace sightline::sim {

// Renders the simulation at `fps`, paced in real time. If `stepPhysics`, the
// source also advances the simulation by the elapsed time (when nothing else does).
std::unique_ptr<FrameSource> openSimulatorSource(std::shared_ptr<Simulation> sim, double fps, bool stepPhysics);

// "sim:NAME" (a built-in scenario name or a JSON scenario file): a fresh
// simulation at 30 fps that steps its own physics. nullptr and `error` for a
// spec that is not "sim:..." or names no scenario.
std::unique_ptr<FrameSource> openSimulatorSpec(const std::string& spec, std::string& error);

}  // namespace sightline::sim
