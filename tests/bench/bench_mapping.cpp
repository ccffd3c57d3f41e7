// Speed of the local map per frame: LocalMap::update (decay, re-anchoring,
// tracing 640 contact rays — one per column of a 640-wide image, 60° field of
// view, up to 3 m) plus toOccupancyGrid (the robot-centred view), on a 6 m map
// at 2 cm and 5 cm cells, with the robot moving and turning every frame.
// Compared with the per-frame OccupancyGrid it replaces in the pipeline.
// Target: well under 1 ms per frame.
//   build-*/tests/bench/bench_mapping --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "sightline/mapping/local_map.hpp"

using namespace sightline;

namespace {

// A fan of column rays: obstacles between 0.8 and 3 m on most columns, free to 3 m on the others.
std::vector<FloorContact> fan(int frame) {
  std::vector<FloorContact> cs;
  const int columns = 640;
  const double half = 30.0 * M_PI / 180;
  for (int k = 0; k < columns; ++k) {
    const double b = half - 2 * half * k / (columns - 1);
    const double r = 0.8 + 2.2 * (0.5 + 0.5 * std::sin(0.02 * k + 0.1 * frame));
    FloorContact c;
    c.column = k;
    c.hit = (k / 80) % 4 != 3;
    const double range = c.hit ? r : 3.0;
    c.nearest = {0.3 * std::cos(b), 0.3 * std::sin(b)};
    c.point = {range * std::cos(b), range * std::sin(b)};
    cs.push_back(c);
  }
  return cs;
}

LocalMapSettings settings(double res_m) {
  LocalMapSettings s;
  s.size_m = 6.0;
  s.resolution_m = res_m;
  return s;
}

void BM_LocalMapFrame(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto s = settings(state.range(0) / 1000.0);
  std::vector<std::vector<FloorContact>> frames;
  for (int f = 0; f < 16; ++f) frames.push_back(fan(f));
  LocalMap map;
  int f = 0;
  for (auto _ : state) {
    // 0.3 m/s and 0.5 rad/s at 30 frames/s.
    const Pose2D pose{0.01 * f, 0.002 * f, 0.0167 * f};
    map.update(frames[f % frames.size()], pose, f / 30.0, s);
    OccupancyGrid g = map.toOccupancyGrid();
    benchmark::DoNotOptimize(g.cells().data);
    ++f;
  }
  state.counters["cells_per_side"] = map.toOccupancyGrid().cellsPerSide();
}

void BM_PerFrameGrid(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto s = settings(state.range(0) / 1000.0);
  const auto contacts = fan(0);
  for (auto _ : state) {
    OccupancyGrid g(s.size_m, s.resolution_m);
    g.integrate(contacts);
    benchmark::DoNotOptimize(g.cells().data);
  }
}

}  // namespace

// Argument: cell size in millimetres.
BENCHMARK(BM_LocalMapFrame)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PerFrameGrid)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);
