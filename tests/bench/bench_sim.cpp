// Simulator speed, single-threaded by construction. The renderer must reach 30
// frames/s at 640x480 on one core (33 ms per frame); issue 10's closed loop at
// 5x real time needs far less (about 3-4 ms per 640x480 frame).
//   build-*/tests/bench/bench_sim --benchmark_filter=BM_Render640x480
#include <benchmark/benchmark.h>

#include "sightline/sim/renderer.hpp"
#include "sightline/sim/simulation.hpp"
#include "sightline/sim/world.hpp"

using namespace sightline;
using namespace sightline::sim;

namespace {

void renderScenario(benchmark::State& state, const std::string& name) {
  const Scenario s = *builtinScenario(name);
  Renderer renderer(s.world, s.camera);
  RenderOutput out;
  std::uint64_t seed = 0;
  Pose2D pose = s.start;
  for (auto _ : state) {
    // Small pose changes so that successive frames differ, as when driving.
    pose.theta_rad = s.start.theta_rad + 0.05 * static_cast<double>(seed % 5);
    renderer.render(pose, out, ++seed);
    benchmark::DoNotOptimize(out.image.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetItemsProcessed(state.iterations() * s.camera.width * s.camera.height);
}

// One benchmark per built-in scenario: BM_Render640x480/corridor, ... (movers at
// their starting poses).
const bool registered = [] {
  for (const auto& name : builtinScenarioNames())
    benchmark::RegisterBenchmark(("BM_Render640x480/" + name).c_str(),
                                 [name](benchmark::State& st) { renderScenario(st, name); })
        ->Unit(benchmark::kMillisecond);
  return true;
}();

// The image alone (what the closed loop renders): the same pixels, no ground
// truth; at 640x480 and at 320x240 (`run --width 320 --height 240`: intrinsics
// halved about the pixel grid). The names stay those the README quotes.
void renderImageCorridor(benchmark::State& state, int divisor) {
  Scenario s = *builtinScenario("corridor");
  CameraModel& c = s.camera;
  c.width /= divisor, c.height /= divisor, c.fx /= divisor, c.fy /= divisor;
  c.cx = (c.cx + 0.5) / divisor - 0.5, c.cy = (c.cy + 0.5) / divisor - 0.5;
  Renderer renderer(s.world, c);
  cv::Mat3b image;
  std::uint64_t seed = 0;
  Pose2D pose = s.start;
  for (auto _ : state) {
    pose.theta_rad = s.start.theta_rad + 0.05 * static_cast<double>(seed % 5);
    renderer.renderImage(pose, image, ++seed);
    benchmark::DoNotOptimize(image.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
void BM_RenderImage640x480Corridor(benchmark::State& state) { renderImageCorridor(state, 1); }
void BM_RenderImage320x240Corridor(benchmark::State& state) { renderImageCorridor(state, 2); }
BENCHMARK(BM_RenderImage640x480Corridor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderImage320x240Corridor)->Unit(benchmark::kMillisecond);

void BM_RendererConstruct(benchmark::State& state) {
  const Scenario s = *builtinScenario("corridor");
  for (auto _ : state) {
    Renderer r(s.world, s.camera);
    benchmark::DoNotOptimize(&r);
  }
}
BENCHMARK(BM_RendererConstruct)->Unit(benchmark::kMillisecond);

void BM_SimRobotStep(benchmark::State& state) {
  const Scenario s = *builtinScenario("office");
  SimRobot robot(s.world, s.robot, s.start);
  robot.setCommand({0.2, 0.3});
  for (auto _ : state) {
    robot.step(0.01);
    benchmark::DoNotOptimize(robot.truePose());
  }
}
BENCHMARK(BM_SimRobotStep);

// Physics with moving obstacles (a walker and a trolley) in the loop.
void BM_SimRobotStepWithMovers(benchmark::State& state) {
  const Scenario s = *builtinScenario("walker");
  SimRobot robot(s.world, s.robot, s.start);
  robot.setCommand({0.2, 0.3});
  for (auto _ : state) {
    robot.step(0.01);
    benchmark::DoNotOptimize(robot.truePose());
  }
}
BENCHMARK(BM_SimRobotStepWithMovers);

}  // namespace
