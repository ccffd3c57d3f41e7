// Speed of each perception detector and of the default fused pipeline
// (colour + edge + time derivative + fusion + contacts) at 320x240 and
// 640x480, on one core (cv::setNumThreads(1)). Target (issue 4): the fused
// pipeline at most 3 ms per 640x480 frame, median.
//   build-*/tests/bench/bench_perception --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <optional>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/control/force_field.hpp"
#include "sightline/eval/scripted_drive.hpp"
#include "sightline/geometry/ground_model.hpp"
#include "sightline/pipeline/pipeline.hpp"
#include "sightline/sim/simulation.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/perception/segmenter.hpp"

using namespace sightline;

namespace {

CameraModel camera(int w, int h) {
  Mount m;
  m.height_m = 0.15;
  m.pitch_deg = 20;
  return CameraModel::withFov(w, h, 60.0, m);
}

// A textured floor with two blocks; the second frame is shifted a little so
// that the time derivative has work to do.
std::vector<cv::Mat> scene(int w, int h) {
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 2; ++k) {
    cv::Mat img(h, w, CV_8UC3, cv::Scalar(110, 120, 130));
    cv::Mat noise(h, w, CV_8UC3);
    cv::RNG rng(7 + k);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 12);
    img += noise;
    const int dx = k * w / 80;
    cv::rectangle(img, cv::Rect(w / 5 + dx, h / 3, w / 5, h / 4), cv::Scalar(40, 40, 190), cv::FILLED);
    cv::rectangle(img, cv::Rect(3 * w / 5 + dx, h / 4, w / 8, h / 3), cv::Scalar(30, 30, 30), cv::FILLED);
    frames.push_back(img);
  }
  return frames;
}

struct Setup {
  ParamTable table;
  ParamValues values;
  AnalyticGroundModel ground;
  std::vector<cv::Mat> frames;
  std::vector<cv::Mat1b> grays;
  cv::Mat1b floorVisible;
  explicit Setup(int w)
      : table([] {
          ParamTable t(perceptionParams());
          t.add(controlParams());
          return t;
        }()),
        values(&table), ground(camera(w, w * 3 / 4)), frames(scene(w, w * 3 / 4)) {
    cv::setNumThreads(1);
    for (auto& f : frames) {
      cv::Mat1b g;
      cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
      grays.push_back(g);
    }
    floorVisible.create(ground.height(), ground.width());
    for (int v = 0; v < ground.height(); ++v)
      for (int u = 0; u < ground.width(); ++u) floorVisible(v, u) = ground.seesFloor(u, v) ? 255 : 0;
  }
};

template <class D>
void runDetector(benchmark::State& state) {
  Setup s(static_cast<int>(state.range(0)));
  D det;
  Evidence e;
  Frame frames[2];
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i % 2, j = (i + 1) % 2;
    frames[k].image = s.frames[k];
    DetectorInput in;
    in.frame = &frames[k];
    in.gray = &s.grays[k];
    in.previous = &frames[j];
    in.previousGray = &s.grays[j];
    in.ground = &s.ground;
    in.floorVisible = &s.floorVisible;
    in.params = &s.values;
    det.detect(in, e);
    benchmark::DoNotOptimize(e.map.data);
    ++i;
  }
}

void BM_Colour(benchmark::State& st) { runDetector<ColourDetector>(st); }
void BM_Edge(benchmark::State& st) { runDetector<EdgeDetector>(st); }
void BM_Temporal(benchmark::State& st) { runDetector<TemporalDetector>(st); }

void BM_FusedPipeline(benchmark::State& state) {
  Setup s(static_cast<int>(state.range(0)));
  ObstacleSegmenter seg;
  SegmentationResult r;
  Frame f;
  size_t i = 0;
  for (auto _ : state) {
    f.image = s.frames[i % 2];
    f.t_s = 0.05 * static_cast<double>(i);
    seg.process(f, s.ground, s.values, r);
    benchmark::DoNotOptimize(r.contacts.data());
    ++i;
  }
}

void BM_Contacts(benchmark::State& state) {
  Setup s(static_cast<int>(state.range(0)));
  ObstacleSegmenter seg;
  SegmentationResult r;
  Frame f;
  f.image = s.frames[0];
  seg.process(f, s.ground, s.values, r);
  for (auto _ : state) {
    auto c = extractContacts(r.obstacleMask, s.ground, 3.0, 3);
    benchmark::DoNotOptimize(c.data());
  }
}

void BM_ForceField(benchmark::State& state) {
  Setup s(static_cast<int>(state.range(0)));
  ObstacleSegmenter seg;
  SegmentationResult r;
  Frame f;
  f.image = s.frames[0];
  seg.process(f, s.ground, s.values, r);
  for (auto _ : state) {
    const ForceResult fr = ForceField::resultant(r.intensity, s.ground, s.values);
    benchmark::DoNotOptimize(fr.fx);
  }
}

// The product path: distinct rendered textured frames through Pipeline::process
// exactly as `sightline-cli process` and the GUI's worker call it — detectors,
// fusion, contacts, local map, force — one result held at a time. The frames
// are the ones `sightline-cli render --scenario <name>` writes (same seed,
// scripted drive and 10 fps), with the true pose as odometry as `process
// --poses` reads it; the sequence starts again (pipeline reset, untimed) after
// its last frame. Its median should match summary.json's "total".
const char* const kProductScenarios[] = {"carpet", "corridor"};
constexpr int kProductFrames = 100;

std::vector<Frame> renderedSequence(const sim::Scenario& sc) {
  sim::Simulation simulation(sc, 1);  // render's default seed
  ScriptedDrive drive(sc);
  const double dt = 1.0 / 10.0, steps = std::ceil(dt / 0.01);  // render's default --fps and its steps
  std::vector<Frame> frames;
  for (int i = 0; i < kProductFrames; ++i) {
    Frame f = simulation.renderFrame();
    f.odomPose = simulation.truePose();
    f.t_s = simulation.time_s();
    f.seq = static_cast<std::uint64_t>(i);
    frames.push_back(std::move(f));
    for (int k = 0; k < steps; ++k) {
      simulation.setCommand(drive.command(simulation.time_s(), simulation.truePose(), simulation.inCollision()));
      simulation.step(dt / steps);
    }
  }
  return frames;
}

// The built-in scenario, or none with the benchmark skipped saying why.
std::optional<sim::Scenario> scenarioOrSkip(benchmark::State& state, const std::string& name) {
  std::string err;
  auto sc = sim::loadScenario(name, err);
  if (!sc) state.SkipWithError(err.c_str());
  return sc;
}

void BM_ProductPath(benchmark::State& state) {
  cv::setNumThreads(1);
  const std::string name = kProductScenarios[state.range(0)];
  const auto sc = scenarioOrSkip(state, name);
  if (!sc) return;
  const std::vector<Frame> frames = renderedSequence(*sc);
  const ParamValues params(&builtinParamTable());
  Pipeline pipeline(sc->camera);
  size_t i = 0;
  for (auto _ : state) {
    if (i == frames.size()) {
      state.PauseTiming();
      pipeline.reset();
      i = 0;
      state.ResumeTiming();
    }
    FrameResultPtr r = pipeline.process(frames[i], params);
    benchmark::DoNotOptimize(r.get());
    ++i;
  }
  state.SetLabel(name);
}

// The colour detector's shadow test (colour.shadow_test, issue 8): the colour
// detector alone on the rendered 640x480 frames of `shadows` and `carpet`
// (renderedSequence), with the input the product path gives it (grey image,
// previous frame, odometry pose, the scenario's ground model), with the test
// off (arg 0) and on (arg 1); the difference is the test's cost. The detector
// starts again (untimed) after the sequence's last frame.
const char* const kShadowScenarios[] = {"shadows", "carpet"};

void BM_ShadowTest(benchmark::State& state) {
  cv::setNumThreads(1);
  const std::string name = kShadowScenarios[state.range(0)];
  const auto sc = scenarioOrSkip(state, name);
  if (!sc) return;
  const std::vector<Frame> frames = renderedSequence(*sc);
  std::vector<cv::Mat1b> grays(frames.size());
  for (size_t k = 0; k < frames.size(); ++k) cv::cvtColor(frames[k].image, grays[k], cv::COLOR_BGR2GRAY);
  ParamValues params(&builtinParamTable());
  if (const std::string m = params.set("colour.shadow_test", state.range(1) ? 1.0 : 0.0); !m.empty()) {
    state.SkipWithError(m.c_str());
    return;
  }
  const auto ground = makeGroundModel(sc->camera);
  auto det = std::make_unique<ColourDetector>();
  Evidence e;
  double shadowPx = 0;
  size_t i = 0;
  for (auto _ : state) {
    if (i == frames.size()) {
      state.PauseTiming();
      det = std::make_unique<ColourDetector>();
      i = 0;
      state.ResumeTiming();
    }
    DetectorInput in;
    in.frame = &frames[i];
    in.gray = &grays[i];
    in.previous = i > 0 ? &frames[i - 1] : nullptr;
    in.previousGray = i > 0 ? &grays[i - 1] : nullptr;
    in.ground = ground.get();
    in.camera = &ground->camera();
    in.floorVisible = &ground->floorVisible();
    in.odomPose = frames[i].odomPose;
    if (i > 0) in.previousOdomPose = frames[i - 1].odomPose;
    in.params = &params;
    det->detect(in, e);
    benchmark::DoNotOptimize(e.map.data);
    if (auto it = e.diagnostics.find("shadow_px"); it != e.diagnostics.end()) shadowPx += it->second;
    ++i;
  }
  state.counters["shadow_px"] = benchmark::Counter(shadowPx, benchmark::Counter::kAvgIterations);
  state.SetLabel(name + (state.range(1) ? " shadow_test=1" : " shadow_test=0"));
}

}  // namespace

BENCHMARK(BM_ProductPath)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShadowTest)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Colour)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Edge)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Temporal)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Contacts)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ForceField)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FusedPipeline)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);
