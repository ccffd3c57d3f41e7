// Speed of `sightline-cli run`: simulated seconds per wall second of the
// stepped closed loop (render + pipeline + control + physics, one thread, OpenCV
// pinned to one thread as `run` does by default) on the
// corridor at 320x240 and 640x480, default parameters, autonomous mode.
// Issue 10 asks for >= 10x real time at 320x240 and >= 5x at 640x480 on one core.
//   build/tests/bench/bench_run --benchmark_min_time=5
// Counters: sim_s_per_wall_s (the figure; it falls on a loaded machine),
// sim_s_per_cpu_s (this process's CPU time, closer to "one free core"),
// pipeline_ms_per_frame (the perception share; the rest is mostly rendering).
#include <benchmark/benchmark.h>

#include <ctime>
#include <opencv2/core.hpp>

#include "sightline/session/live_session.hpp"

using namespace sightline;

namespace {

double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void runClosedLoop(benchmark::State& state, int width, int height) {
  cv::setNumThreads(1);  // one core, as `run --threads 1` (its default)
  session::SessionOptions opt;
  opt.scenario = "corridor";
  opt.stepped = true;
  opt.simLink = "direct";
  opt.width = width;
  opt.height = height;
  std::string err;
  auto s = session::LiveSession::create(opt, err);
  if (!s) {
    state.SkipWithError(err.c_str());
    return;
  }
  s->control().setMode(DriveMode::Autonomous);
  double simStart = 0, simEnd = 0, wall = 0, cpu = 0, pipeline_ms = 0;
  long long frames = 0;
  bool first = true;
  for (auto _ : state) {
    const double w0 = monotonicSeconds(), c0 = cpuSeconds();
    const session::StepReport rep = s->stepControlPeriod();  // one 50 ms control period
    wall += monotonicSeconds() - w0;
    cpu += cpuSeconds() - c0;
    if (first) simStart = rep.t_s - 0.05, first = false;
    simEnd = rep.t_s;
    if (rep.latest && rep.frames > 0) pipeline_ms += rep.frames * rep.latest->timing("total"), frames += rep.frames;
    benchmark::DoNotOptimize(rep.output.command.v_mps);
  }
  const double sim_s = simEnd - simStart;
  state.counters["sim_s_per_wall_s"] = wall > 0 ? sim_s / wall : 0;
  state.counters["sim_s_per_cpu_s"] = cpu > 0 ? sim_s / cpu : 0;
  // How much of a period is perception (the rest: rendering, physics, control).
  state.counters["pipeline_ms_per_frame"] = frames > 0 ? pipeline_ms / static_cast<double>(frames) : 0;
}

void BM_Run320x240(benchmark::State& st) { runClosedLoop(st, 320, 240); }
void BM_Run640x480(benchmark::State& st) { runClosedLoop(st, 640, 480); }
BENCHMARK(BM_Run320x240)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Run640x480)->Unit(benchmark::kMillisecond);

}  // namespace
