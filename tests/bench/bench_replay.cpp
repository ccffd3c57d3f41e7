// Replay seek time (issue 11: "replay seeks to any frame in <= 100 ms").
// A 60-frame 640x480 recording of the corridor scenario is written with the
// Recorder itself, then:
//  - BM_ReplaySourceSeek: seek to a random frame and get it out of the source
//    (PNG decode + pose), what the capture thread waits for;
//  - BM_SessionSeekToResult: a paused LiveSession on the recording, seek to a
//    random frame until the pipeline's result for that frame is published
//    (the GUI shows it at its next 33 ms repaint);
//  - BM_RecorderFrame: one 640x480 frame queued, encoded and written (the
//    writer thread's cost per frame, off the pipeline's thread).
//   build/tests/bench/bench_replay
#include <benchmark/benchmark.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <random>

#include "sightline/pipeline/pipeline.hpp"
#include "sightline/session/live_session.hpp"
#include "sightline/session/recorder.hpp"
#include "sightline/session/replay_source.hpp"
#include "sightline/sim/simulation.hpp"

using namespace sightline;
using namespace sightline::session;
namespace fs = std::filesystem;

namespace {

const fs::path& recordingDir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("sightline_bench_replay_" + std::to_string(::getpid()));
    fs::remove_all(d);
    sim::Simulation simulation(*sim::builtinScenario("corridor"), 1);
    std::string err;
    auto rec = Recorder::open(d.string(), simulation.camera(), ParamValues(&builtinParamTable()), {}, err);
    if (!rec) throw std::runtime_error(err);
    for (int i = 0; i < 60; ++i) {
      auto r = std::make_shared<FrameResult>();
      r->frame = simulation.renderFrame();
      r->frame.t_s = 0.1 * i;
      rec->addFrame(r);
      while (rec->stats().framesWritten < static_cast<std::uint64_t>(i + 1))
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      simulation.setCommand(Twist{0.2, 0.1});
      simulation.step(0.1);
    }
    rec->stop();
    return d;
  }();
  static const struct Remove {
    ~Remove() { fs::remove_all(dir); }
  } remove;
  return dir;
}

void BM_ReplaySourceSeek(benchmark::State& state) {
  std::string err;
  auto src = ReplaySource::open(recordingDir().string(), err);
  if (!src) return state.SkipWithError(err.c_str());
  src->setPlaying(false);
  std::mt19937 rng(7);
  std::uniform_int_distribution<long long> pick(0, src->frameCount() - 1);
  for (auto _ : state) {
    src->seek(pick(rng));
    std::optional<Frame> f;
    while (!f) f = src->next(err);
    src->frameConsumed(f->seq);
    benchmark::DoNotOptimize(f->image.data);
  }
}
BENCHMARK(BM_ReplaySourceSeek)->Unit(benchmark::kMillisecond);

void BM_SessionSeekToResult(benchmark::State& state) {
  SessionOptions o;
  o.source = recordingDir().string();
  std::string err;
  auto s = LiveSession::create(o, err);
  if (!s) return state.SkipWithError(err.c_str());
  std::mutex m;
  std::condition_variable cv;
  std::string lastName;
  s->addResultObserver([&](const FrameResultPtr& r) {
    std::lock_guard lk(m);
    lastName = r->frame.name;
    cv.notify_all();
  });
  s->replay()->setPlaying(false);
  s->start();
  std::mt19937 rng(11);
  std::uniform_int_distribution<long long> pick(0, s->replay()->frameCount() - 1);
  long long previous = -1;
  for (auto _ : state) {
    long long target = pick(rng);
    if (target == previous) target = (target + 1) % s->replay()->frameCount();
    previous = target;
    char name[16];
    std::snprintf(name, sizeof name, "%06lld", target);
    s->replay()->seek(target);
    std::unique_lock lk(m);
    if (!cv.wait_for(lk, std::chrono::seconds(5), [&] { return lastName == name; })) {
      state.SkipWithError("no result for the frame sought within 5 s");
      break;
    }
  }
  s->stop();
}
BENCHMARK(BM_SessionSeekToResult)->Unit(benchmark::kMillisecond)->UseRealTime();

// The 60-frame recording played through a LiveSession as fast as the pipeline
// takes frames: time per frame, and no frame dropped.
void BM_SessionReplayAsFastAsProcessed(benchmark::State& state) {
  SessionOptions o;
  o.source = recordingDir().string();
  std::string err;
  auto s = LiveSession::create(o, err);
  if (!s) return state.SkipWithError(err.c_str());
  std::atomic<int> results{0};
  std::atomic<std::uint64_t> dropped{0};
  s->addResultObserver([&](const FrameResultPtr& r) {
    ++results;
    dropped = r->sourceDropped;
  });
  s->replay()->setSpeed(0);
  s->replay()->setPlaying(false);
  s->start();
  int frames = 0;
  for (auto _ : state) {
    const int before = results;
    s->replay()->seek(0);
    s->replay()->setPlaying(true);
    while (!s->replay()->state().atEnd || results - before < s->replay()->frameCount())
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    frames += results - before;
  }
  s->stop();
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["dropped"] = static_cast<double>(dropped);
}
BENCHMARK(BM_SessionReplayAsFastAsProcessed)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_RecorderFrame(benchmark::State& state) {
  sim::Simulation simulation(*sim::builtinScenario("corridor"), 1);
  auto r = std::make_shared<FrameResult>();
  r->frame = simulation.renderFrame();
  const fs::path d = recordingDir().string() + "_writer";
  fs::remove_all(d);
  std::string err;
  auto rec = Recorder::open(d.string(), simulation.camera(), ParamValues(&builtinParamTable()), {}, err);
  if (!rec) return state.SkipWithError(err.c_str());
  std::uint64_t n = 0;
  for (auto _ : state) {
    rec->addFrame(r);
    ++n;
    while (rec->stats().framesWritten + rec->stats().framesDropped < n) std::this_thread::yield();
  }
  rec->stop();
  fs::remove_all(d);
}
BENCHMARK(BM_RecorderFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
