#pragma once
// LiveSession's private state, shared by the builder (session_builder.cpp) and
// the runtime (live_session.cpp).
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "sightline/perception/detectors.hpp"
#include "sightline/session/live_session.hpp"
#include "sightline/session/recorder.hpp"
#include "sightline/session/replay_source.hpp"
#include "sightline/sim/arcos_server.hpp"
#include "sightline/sim/simulation.hpp"

namespace sightline::session {

// Observers of one kind: add/remove from any thread; notify copies the list so
// a callback may remove itself and never runs under our lock.
template <typename F>
class ObserverList {
 public:
  void add(int id, F f) {
    std::lock_guard lk(m_);
    list_.emplace_back(id, std::make_shared<F>(std::move(f)));
  }
  void remove(int id) {
    std::lock_guard lk(m_);
    std::erase_if(list_, [id](const auto& e) { return e.first == id; });
  }
  bool empty() const {
    std::lock_guard lk(m_);
    return list_.empty();
  }
  template <typename... A>
  void notify(const A&... args) const {
    std::vector<std::shared_ptr<F>> copy;
    {
      std::lock_guard lk(m_);
      for (const auto& e : list_) copy.push_back(e.second);
    }
    for (const auto& f : copy) (*f)(args...);
  }

 private:
  mutable std::mutex m_;
  std::vector<std::pair<int, std::shared_ptr<F>>> list_;
};

struct LiveSession::Impl {
  explicit Impl(const SessionOptions& o) : opt(o), control(o.controlRate_hz) {}

  SessionOptions opt;
  LiveSession* owner = nullptr;  // for status() from the monitor thread
  std::shared_ptr<sim::Simulation> sim;
  std::unique_ptr<sim::ArcosSimServer> server;
  CameraModel camera;
  ParamValues initialParams;
  std::unique_ptr<CaptureThread> capture;    // threaded mode
  std::unique_ptr<PipelineWorker> worker;    // threaded mode
  std::unique_ptr<Pipeline> pipeline;        // stepped mode
  ControlLoop control;

  mutable std::mutex m;  // guards the members below
  ParamValues params;                // stepped mode's current parameters
  std::uint64_t paramsVersion = 1;   // counts setParams() calls
  FrameResultPtr latest;
  std::string linkDescription = "none";
  std::string lastSourceError, lastWorkerError;
  bool endReported = false;
  std::uint64_t replayEndsReported = 0;
  std::vector<std::string> warnings;  // start-up notices (a default camera, a cut-off recording)

  ReplaySource* replay = nullptr;      // the capture thread's source when it is a recording
  mutable std::mutex recM;             // guards recorder
  std::shared_ptr<Recorder> recorder;  // while recording
  std::shared_ptr<Recorder> activeRecorder() const {
    std::lock_guard lk(recM);
    return recorder;
  }

  std::atomic<bool> connecting{false};
  std::thread connectThread;

  ObserverList<ResultObserver> resultObs;
  ObserverList<StatusObserver> statusObs;
  ObserverList<EventObserver> eventObs;
  std::atomic<int> nextObserverId{1};

  bool started = false;
  std::thread monitor;
  std::mutex monitorM;
  std::condition_variable monitorCv;
  bool monitorStop = false;

  // Stepped mode's clock: integer counts so that times never drift.
  std::uint64_t frameIndex = 0, tickIndex = 0;
  double physicsNow_s = 0;
  std::uint64_t steppedProcessed = 0;
  ParamValues steppedParams;               // the stepping thread's copy of params
  std::uint64_t steppedParamsVersion = 0;  // the paramsVersion it was copied at

  std::shared_ptr<RobotLink> makeSimulatorLink(std::string& error);
  std::unique_ptr<FrameSource> openSource(std::string& error);
  bool resolveCamera(const FrameSource* source, std::string& error);
  void onResult(const FrameResultPtr& r);
  void event(SessionEventKind k, const std::string& msg) {
    if (auto rec = activeRecorder()) rec->addEvent(monotonicSeconds(), toString(k), msg);
    eventObs.notify(SessionEvent{k, msg});
  }
  void feedRecorder(std::uint64_t tick, double now_s);  // the monitor's 10 Hz rows: command, odometry, link status
  void checkErrors();  // compares capture/worker errors with the last reported ones
  void monitorLoop();
  void advancePhysics(double target_s);
  void processSteppedFrame();
  std::pair<bool, bool> linkContact() const;  // the link's (bumped, stalled) flags, for the planner
  void joinConnect() {
    if (connectThread.joinable()) connectThread.join();
  }
};

}  // namespace sightline::session
