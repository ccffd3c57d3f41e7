// Seed 004 (Bonin-Font & Ortiz) chain: feature tracking, IPT classification,
// edge tracing to the floor contact, evidence — on rendered 640x480 frames of
// a moving robot, one core (cv::setNumThreads(1)). Target (issue 8): <= 12 ms
// per frame with the default features.
//   build/tests/bench/bench_seed004 --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// BM_Seed004Accuracy/* runs once per hard scenario and reports, as counters,
// the share of floor features called floor, of (IPT-visible) obstacle features
// called obstacle, and the median / 90th-percentile row error of traced
// contacts against the rendered ground truth, under noisy odometry.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../unit/perception/seed004_scene.hpp"

using namespace sightline;
using namespace sightline::features;
using namespace sightline::test004;

namespace {

constexpr int kFrames = 30;
constexpr double kStep_m = 0.012;  // 0.36 m/s at 30 fps

const std::vector<SeqFrame>& sequence(const std::string& scenario) {
  static std::map<std::string, std::vector<SeqFrame>> cache;
  auto it = cache.find(scenario);
  if (it == cache.end()) {
    const auto s = sim::builtinScenario(scenario);
    if (!s) throw std::runtime_error("no built-in scenario " + scenario);
    it = cache.emplace(scenario, renderDrive(s->world, s->camera, kFrames, kStep_m, 0.0015, 0.001, 5, {}, s->start))
             .first;
  }
  return it->second;
}

struct Runner {
  ParamTable table{IptDetector::params()};
  ParamValues values{&table};
  IptDetector det;
  AnalyticGroundModel ground{sim::defaultSimCamera()};
  std::vector<cv::Mat> grays;
  std::vector<Frame> frames;
  explicit Runner(const std::vector<SeqFrame>& seq) {
    for (const auto& f : seq) {
      cv::Mat g;
      cv::cvtColor(f.render.image, g, cv::COLOR_BGR2GRAY);
      grays.push_back(g);
      Frame fr;
      fr.image = f.render.image;
      fr.odomPose = f.odomPose;
      frames.push_back(fr);
    }
  }
  void step(size_t i, Evidence& ev) {
    DetectorInput in;
    in.frame = &frames[i];
    in.gray = &grays[i];
    in.ground = &ground;
    in.params = &values;
    det.detect(in, ev);
  }
};

void BM_Seed004Chain(benchmark::State& state) {
  cv::setNumThreads(1);
  Runner r(sequence("corridor"));
  r.values.set("ipt.features", static_cast<double>(state.range(0)));
  Evidence ev;
  size_t i = 0;
  double features = 0, obstacle = 0, contacts = 0, timed = 0;
  const size_t warm = 6;  // frames before the first pair (untimed)
  for (auto _ : state) {
    if (i == 0) {
      state.PauseTiming();
      r.det.reset();
      for (; i < warm; ++i) r.step(i, ev);
      state.ResumeTiming();
    }
    r.step(i, ev);
    const auto& d = ev.diagnostics;
    if (d.count("features")) {
      features += d.at("features");
      obstacle += d.at("features_obstacle") + d.at("features_above_horizon");
      contacts += d.at("contacts");
    }
    ++timed;
    i = (i + 1) % r.frames.size();
  }
  state.counters["features"] = features / timed;
  state.counters["obstacle_features"] = obstacle / timed;
  state.counters["contacts"] = contacts / timed;
}
BENCHMARK(BM_Seed004Chain)->Arg(0)->Arg(1)->Arg(2)->ArgName("features")->Unit(benchmark::kMillisecond);

// Parts of the default chain on the same frames.
void BM_Seed004TrackOnly(benchmark::State& state) {
  cv::setNumThreads(1);
  Runner r(sequence("corridor"));
  const ChainParams p = chainParamsFrom(r.values);
  FeatureTracker t;
  size_t i = 0;
  for (auto _ : state) {
    t.push(r.grays[i], p.tracker);
    i = (i + 1) % r.frames.size();
    if (i == 0) t.reset();
  }
}
BENCHMARK(BM_Seed004TrackOnly)->Unit(benchmark::kMillisecond);

void BM_Seed004Accuracy(benchmark::State& state, const std::string& scenario) {
  cv::setNumThreads(1);
  const auto& seq = sequence(scenario);
  const CameraModel cam = sim::defaultSimCamera();
  int floorN = 0, floorOk = 0, obstN = 0, obstOk = 0, tracedN = 0, falseContacts = 0, contactsN = 0;
  std::vector<int> rowErr, colErr;
  int colsNear = 0, colsNearWithEvidence = 0, colsFalseNear = 0, colsAll = 0;
  AnalyticGroundModel ground(cam);
  for (auto _ : state) {
    Runner r(seq);
    Evidence ev;
    for (size_t i = 0; i < seq.size(); ++i) {
      r.step(i, ev);
      const IptFeatureChain& c = r.det.chain();
      if (!c.hasPair()) continue;
      const auto& gt = seq[i].render;
      if (i == 20) dumpDebug("acc_" + scenario, gt.image, c);  // only with SEED004_DEBUG_DIR
      const double H = cam.mount.height_m, b = c.pairBaseline_m();
      const double hMin = 2 * 0.02 * H / (b + 2 * 0.02);  // IPT-visible: b h / (H - h) > 2 beta
      for (const ClassifiedFeature& f : c.features()) {
        if (f.cls == FeatureClass::Rejected || f.cls == FeatureClass::Far) continue;
        const int truth = truthAt(gt, f.curPx);
        if (truth == 0) {
          ++floorN;
          floorOk += f.cls == FeatureClass::Floor;
        } else if (truth == 1 && heightAt(gt, cam, f.curPx) >= hMin) {
          ++obstN;
          obstOk += f.cls == FeatureClass::Obstacle || f.cls == FeatureClass::Above;
        }
      }
      for (const Contact& ct : c.contacts()) {
        ++contactsN;
        const int id = gt.objectId(ct.featurePx);
        if (gt.label(ct.featurePx) == 0) ++falseContacts;
        if (id == 0 || !ct.traced) continue;
        int base = -1;
        for (int v = gt.objectId.rows - 1; v >= 0 && base < 0; --v)
          if (gt.objectId(v, ct.contactPx.x) == id) base = v;
        if (base < 0) continue;
        ++tracedN;
        rowErr.push_back(std::abs(ct.contactPx.y - base));
      }
      // Per column: the true nearest obstacle row (lowest non-floor pixel)
      // against the evidence's lowest obstacle row.
      for (int u = 0; u < gt.label.cols; u += 4) {
        int truthRow = -1, evRow = -1;
        for (int v = gt.label.rows - 1; v >= 0 && truthRow < 0; --v)
          if (gt.label(v, u)) truthRow = v;
        for (int v = gt.label.rows - 1; v >= 0 && evRow < 0; --v)
          if (ev.map(v, u) > 0.5f) evRow = v;
        ++colsAll;
        if (evRow >= 0 && evRow > truthRow + 4) ++colsFalseNear;
        const int below = std::min(truthRow + 1, gt.label.rows - 1);
        if (truthRow >= 0 && ground.seesFloor(u, below) && ground.floorAtPixel(u, below).range_m() < 1.5) {
          ++colsNear;
          if (evRow >= 0) {
            ++colsNearWithEvidence;
            colErr.push_back(std::abs(evRow - truthRow));
          }
        }
      }
    }
  }
  std::sort(colErr.begin(), colErr.end());
  state.counters["cols_false_near_pct"] = colsAll ? 100.0 * colsFalseNear / colsAll : -1;
  state.counters["cols_obst_1p5m_with_evidence_pct"] = colsNear ? 100.0 * colsNearWithEvidence / colsNear : -1;
  state.counters["cols_obst_1p5m_row_err_med"] = colErr.empty() ? -1 : colErr[colErr.size() / 2];
  std::sort(rowErr.begin(), rowErr.end());
  auto pct = [&](double q) { return rowErr.empty() ? -1.0 : double(rowErr[size_t(q * (rowErr.size() - 1))]); };
  state.counters["floor_as_floor_pct"] = floorN ? 100.0 * floorOk / floorN : -1;
  state.counters["floor_features"] = floorN;
  state.counters["obst_as_obst_pct"] = obstN ? 100.0 * obstOk / obstN : -1;
  state.counters["obst_features"] = obstN;
  state.counters["contacts_from_floor_pct"] = contactsN ? 100.0 * falseContacts / contactsN : -1;
  state.counters["contact_row_err_med"] = pct(0.5);
  state.counters["contact_row_err_p90"] = pct(0.9);
  state.counters["traced_contacts"] = tracedN;
}
BENCHMARK_CAPTURE(BM_Seed004Accuracy, corridor, std::string("corridor"))->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Seed004Accuracy, shadows, std::string("shadows"))->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Seed004Accuracy, camouflage, std::string("camouflage"))->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Seed004Accuracy, carpet, std::string("carpet"))->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Seed004Accuracy, dim, std::string("dim"))->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {
// The edge map of the contact tracer alone (5x5 Gaussian + Canny).
void BM_Seed004EdgeMap(benchmark::State& state) {
  cv::setNumThreads(1);
  Runner r(sequence("corridor"));
  cv::Mat blurred, edges;
  for (auto _ : state) {
    cv::GaussianBlur(r.grays[10], blurred, cv::Size(5, 5), 1.2, 1.2, cv::BORDER_REPLICATE);
    cv::Canny(blurred, edges, 20, 60, 3, state.range(0) != 0);
  }
}
BENCHMARK(BM_Seed004EdgeMap)->Arg(0)->Arg(1)->ArgName("l2")->Unit(benchmark::kMillisecond);

void BM_Seed004Corners(benchmark::State& state) {
  cv::setNumThreads(1);
  Runner r(sequence("corridor"));
  std::vector<cv::Point2f> c;
  for (auto _ : state) cv::goodFeaturesToTrack(r.grays[10], c, 300, 0.01, 8, cv::noArray(), 3);
}
BENCHMARK(BM_Seed004Corners)->Unit(benchmark::kMillisecond);
}  // namespace
