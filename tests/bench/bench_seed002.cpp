// Seed 002 two-frame detectors: speed at 640x480 (the simulator's default
// camera) and accuracy on moving sequences of the hard scenarios with the
// simulator's noisy odometry (counters; ground truth from the renderer).
//   bench_seed002 --benchmark_filter=Speed     timings
//   bench_seed002 --benchmark_filter=Accuracy  floor IoU / obstacle called floor
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/pipeline/pipeline.hpp"
#include "sightline/perception/two_frame/region_disparity_detector.hpp"
#include "sightline/perception/two_frame/region_segmentation.hpp"
#include "sightline/perception/two_frame/warp_subtract_detector.hpp"
#include "sightline/sim/simulation.hpp"

using namespace sightline;

namespace {

struct Sequence {
  CameraModel cam;
  std::unique_ptr<AnalyticGroundModel> ground;
  std::vector<Frame> frames;
  std::vector<cv::Mat1b> labels;  // 255 obstacle
};

// `frames` frames at 30 fps driving at v_mps (odometry from the simulator: noisy).
const Sequence& sequence(const std::string& scenario, int frames = 40, double v_mps = 0.3, double w_radps = 0.0) {
  static std::map<std::string, Sequence> cache;
  cv::setNumThreads(1);  // one core, as the budgets
  const std::string key = scenario + "/" + std::to_string(frames) + "/" + std::to_string(v_mps) + "/" +
                          std::to_string(w_radps);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Sequence s;
  auto sc = sim::builtinScenario(scenario);
  if (!sc) throw std::runtime_error("no scenario " + scenario);
  sim::Simulation simu(*sc, 1);
  s.cam = simu.camera();
  s.ground = std::make_unique<AnalyticGroundModel>(s.cam);
  simu.setCommand({v_mps, w_radps});
  for (int i = 0; i < frames; ++i) {
    for (int k = 0; k < 4; ++k) simu.step(1.0 / 120.0);
    sim::RenderOutput gt;
    s.frames.push_back(simu.renderFrame(&gt));
    s.labels.push_back(gt.label.clone());
  }
  return cache.emplace(key, std::move(s)).first->second;
}

struct Params {
  ParamTable table;
  std::unique_ptr<ParamValues> values;
  Params() {
    table.add(WarpSubtractDetector::params());
    table.add(RegionDisparityDetector::params());
    values = std::make_unique<ParamValues>(&table);
  }
};

DetectorInput input(const Sequence& s, size_t i, const ParamValues& p) {
  DetectorInput in;
  in.frame = &s.frames[i];
  in.ground = s.ground.get();
  in.params = &p;
  return in;
}

// Times detect() on frames that have a pair (the first `warm` frames, fed
// untimed after each reset, fill the buffer).
void timeDetector(benchmark::State& state, Detector& det, const ParamValues& p) {
  const Sequence& s = sequence("shadows");
  const size_t warm = 8;
  Evidence ev;
  size_t i = s.frames.size();
  int paired = 0, timed = 0;
  for (auto _ : state) {
    if (i >= s.frames.size()) {
      state.PauseTiming();
      det.reset();
      for (size_t k = 0; k < warm; ++k) det.detect(input(s, k, p), ev);
      i = warm;
      state.ResumeTiming();
    }
    det.detect(input(s, i++, p), ev);
    paired += ev.diagnostics["pair_status"] == 0;
    ++timed;
  }
  state.counters["paired_fraction"] = timed ? static_cast<double>(paired) / timed : 0;
}

void Speed_WarpSubtract_640x480(benchmark::State& state) {
  Params p;
  p.values->set("warp_subtract.refine", static_cast<double>(state.range(0)));
  p.values->set("warp_subtract.working_width_px", static_cast<double>(state.range(1)));
  WarpSubtractDetector det;
  timeDetector(state, det, *p.values);
}
BENCHMARK(Speed_WarpSubtract_640x480)->ArgNames({"refine", "width"})->Args({0, 320})->Args({0, 640})->Args({1, 320})
    ->Unit(benchmark::kMillisecond);

void Speed_RegionDisparityChain_640x480(benchmark::State& state) {
  Params p;
  p.values->set("region_disparity.refine", static_cast<double>(state.range(0)));
  RegionDisparityDetector det;
  timeDetector(state, det, *p.values);
}
BENCHMARK(Speed_RegionDisparityChain_640x480)->ArgNames({"refine"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void Speed_Segmentation_320x240(benchmark::State& state) {
  const Sequence& s = sequence("shadows");
  cv::Mat small;
  cv::resize(s.frames[10].image, small, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
  two_frame::RegionSegmenter seg;
  two_frame::Segmentation out;
  for (auto _ : state) {
    seg.segment(small, static_cast<double>(state.range(0)), out);
    benchmark::DoNotOptimize(out.count);
  }
  state.counters["regions"] = out.count;
}
BENCHMARK(Speed_Segmentation_320x240)->ArgNames({"E"})->Arg(20)->Unit(benchmark::kMillisecond);

// Accuracy over a moving sequence, frames with a pair only, evaluated below
// the horizon: predicted floor = evidence < 0.5, obstacle = evidence > 0.5.
void accuracy(benchmark::State& state, const std::string& scenario, const std::string& which) {
  const Sequence& s = sequence(scenario);
  Params p;
  p.values->set(which + ".refine", static_cast<double>(state.range(0)));
  std::unique_ptr<Detector> det;
  if (which == "warp_subtract") det = std::make_unique<WarpSubtractDetector>();
  else det = std::make_unique<RegionDisparityDetector>();
  double inter = 0, uni = 0, obst = 0, obstFloor = 0;
  int paired = 0;
  for (auto _ : state) {
    det->reset();
    inter = uni = obst = obstFloor = 0;
    paired = 0;
    Evidence ev;
    for (size_t i = 0; i < s.frames.size(); ++i) {
      det->detect(input(s, i, *p.values), ev);
      if (ev.diagnostics["pair_status"] != 0) continue;
      ++paired;
      const auto& hr = s.ground->horizonRow();
      for (int v = 0; v < ev.map.rows; ++v)
        for (int u = 0; u < ev.map.cols; ++u) {
          if (v < hr[static_cast<size_t>(u)]) continue;
          const bool gtFloor = s.labels[i](v, u) == 0;
          const float e = ev.map(v, u);
          const bool prFloor = e < 0.5f;
          inter += gtFloor && prFloor;
          uni += gtFloor || prFloor;
          if (!gtFloor) {
            ++obst;
            obstFloor += prFloor;
          }
        }
    }
  }
  if (const char* dump = std::getenv("SEED002_DUMP")) {  // the last frame, for looking at
    Evidence ev;
    det->reset();
    for (size_t i = 0; i < s.frames.size(); ++i) det->detect(input(s, i, *p.values), ev);
    const std::string base = std::string(dump) + "/" + scenario + "_" + which;
    cv::imwrite(base + "_evidence.png", ev.map * 255);
    cv::imwrite(base + "_label.png", s.labels.back());
    cv::imwrite(base + "_image.png", s.frames.back().image);
  }
  state.counters["floor_iou"] = uni > 0 ? inter / uni : 0;
  state.counters["obstacle_called_floor"] = obst > 0 ? obstFloor / obst : 0;
  state.counters["paired_frames"] = paired;
}

void Accuracy_RegionDisparity(benchmark::State& state, const char* scenario) {
  accuracy(state, scenario, "region_disparity");
}
void Accuracy_WarpSubtract(benchmark::State& state, const char* scenario) {
  accuracy(state, scenario, "warp_subtract");
}
// Each runs once (a whole sequence); refine 0 / 1 = the odometry homography / planar refinement.
#define SEED002_ACCURACY(fn, name)                                                                           \
  BENCHMARK_CAPTURE(fn, name, #name)->ArgNames({"refine"})->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond)
SEED002_ACCURACY(Accuracy_RegionDisparity, shadows);
SEED002_ACCURACY(Accuracy_RegionDisparity, camouflage);
SEED002_ACCURACY(Accuracy_RegionDisparity, carpet);
SEED002_ACCURACY(Accuracy_RegionDisparity, corridor);
SEED002_ACCURACY(Accuracy_WarpSubtract, shadows);
SEED002_ACCURACY(Accuracy_WarpSubtract, camouflage);
SEED002_ACCURACY(Accuracy_WarpSubtract, carpet);
SEED002_ACCURACY(Accuracy_WarpSubtract, corridor);

}  // namespace

// ---- The product path (issue 8 budgets): Pipeline::process on 640x480 frames
// of a forward drive with the simulator's noisy odometry, exactly as `process`
// and the GUI worker call it, one core. Configurations:
//   0 the defaults (appearance fusion)     1 the defaults + geometry.verify
//   2 warp_subtract alone                  3 region_disparity alone (the 002 chain)
//   4 ipt alone (the 004 chain)
// Counter "geometry_ms": the verification stage alone; "paired": frames on
// which the two-frame stage had a pair.
namespace {

ParamValues productConfig(int which) {
  ParamValues p(&builtinParamTable());
  if (which == 1) p.set("geometry.verify", 1);
  if (which >= 2) {
    for (const char* d : {"colour", "edge", "temporal", "histogram", "li", "warp_subtract", "region_disparity", "ipt"})
      p.set(std::string(d) + ".enabled", 0);
    const char* only = which == 2 ? "warp_subtract" : which == 3 ? "region_disparity" : "ipt";
    p.set(std::string(only) + ".enabled", 1);
    p.set(std::string("fusion.w_") + only, 1.0);
  }
  return p;
}

void Speed_ProductPath_640x480(benchmark::State& state) {
  cv::setNumThreads(1);
  const Sequence& s = sequence("shadows", 60, 0.3);
  const ParamValues params = productConfig(static_cast<int>(state.range(0)));
  Pipeline pipeline(s.cam);
  // One untimed pass builds the per-camera tables (undistortion maps, ground model).
  for (const Frame& f : s.frames) pipeline.process(f, params);
  pipeline.reset();
  size_t i = 0;
  double geoMs = 0, paired = 0, n = 0;
  for (auto _ : state) {
    if (i == s.frames.size()) {  // start the drive again (the buffers see a new sequence)
      state.PauseTiming();
      pipeline.reset();
      i = 0;
      state.ResumeTiming();
    }
    FrameResultPtr r = pipeline.process(s.frames[i++], params);
    benchmark::DoNotOptimize(r.get());
    geoMs += r->timing("geometry");
    const auto it = r->seg.geometry.find("ran");
    paired += it != r->seg.geometry.end() && it->second > 0;
    for (const auto& [name, ev] : r->seg.evidence) {
      const auto ps = ev.diagnostics.find("pair_status");
      if (ps != ev.diagnostics.end()) paired += ps->second == 0;
    }
    ++n;
  }
  state.counters["geometry_ms"] = n > 0 ? geoMs / n : 0;
  state.counters["paired"] = n > 0 ? paired / n : 0;
}
BENCHMARK(Speed_ProductPath_640x480)->ArgNames({"config"})->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

}  // namespace
