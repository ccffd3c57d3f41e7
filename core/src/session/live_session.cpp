#include <chrono>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "session_impl.hpp"
#include "sightline/robot/link_factory.hpp"

namespace sightline::session {

const char* toString(SessionEventKind k) {
  switch (k) {
    case SessionEventKind::SourceError: return "source error";
    case SessionEventKind::SourceEnded: return "source ended";
    case SessionEventKind::WorkerError: return "pipeline error";
    case SessionEventKind::LinkChanged: return "link changed";
  }
  return "?";
}

LiveSession::LiveSession(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) { impl_->owner = this; }

LiveSession::~LiveSession() {
  impl_->joinConnect();
  stop();
  stopRecording();
  if (auto l = impl_->control.link()) l->disconnect();
  if (impl_->server) impl_->server->stop();
}

// ---- threaded mode ---------------------------------------------------------

void LiveSession::start() {
  Impl& s = *impl_;
  if (s.opt.stepped || s.started) return;
  s.started = true;
  s.capture->start();
  s.worker->start(s.capture.get());
  s.control.start();
  {
    std::lock_guard lk(s.monitorM);
    s.monitorStop = false;
  }
  s.monitor = std::thread([&s] { s.monitorLoop(); });
}

void LiveSession::stop() {
  Impl& s = *impl_;
  if (!s.started) return;
  s.started = false;
  {
    std::lock_guard lk(s.monitorM);
    s.monitorStop = true;
  }
  s.monitorCv.notify_all();
  if (s.monitor.joinable()) s.monitor.join();
  s.control.stop();  // sends a zero command
  s.worker->stop();
  s.capture->stop();
}

bool LiveSession::running() const { return impl_->started; }

void LiveSession::Impl::onResult(const FrameResultPtr& r) {
  control.perceptionResult(*r);  // the planner's command reaches the arbiter first
  {
    std::lock_guard lk(m);
    latest = r;
  }
  if (replay) replay->frameConsumed(r->frame.seq);
  if (auto rec = activeRecorder()) rec->addFrame(r);  // queued, never waits
  resultObs.notify(r);
}

void LiveSession::Impl::checkErrors() {
  std::string srcErr = capture ? capture->error() : std::string();
  const bool ended = capture && capture->finished();
  std::string workErr = worker ? worker->lastError() : std::string();
  bool newSrc = false, newWork = false, newEnd = false;
  {
    std::lock_guard lk(m);
    if (srcErr != lastSourceError) newSrc = !(lastSourceError = srcErr).empty();
    if (workErr != lastWorkerError) newWork = !(lastWorkerError = workErr).empty();
    if (ended && !endReported) newEnd = endReported = true;
  }
  if (newSrc) event(SessionEventKind::SourceError, srcErr);
  if (newWork) event(SessionEventKind::WorkerError, workErr);
  if (newEnd) event(SessionEventKind::SourceEnded, srcErr.empty() ? "the source has no more frames" : srcErr);
  if (replay) {
    // A recording does not finish at its end (a seek brings it back): say so each time it gets there.
    const ReplayState st = replay->state();
    if (st.endCount != replayEndsReported) {
      replayEndsReported = st.endCount;
      char text[160];
      std::snprintf(text, sizeof text, "end of the recording (%lld frames, %.1f s): play or seek to see it again",
                    st.count, st.duration_s);
      event(SessionEventKind::SourceEnded, text);
    }
  }
}

void LiveSession::Impl::feedRecorder(std::uint64_t tick, double now) {
  const auto rec = activeRecorder();
  if (!rec) return;
  const ArbiterOutput out = control.lastOutput();
  rec->addCommand(now, out.command, out.reason);
  if (const auto l = control.link()) {
    if (const auto odo = l->latestOdometry()) rec->addOdometry(*odo);
    if (tick % 10 == 0) rec->addLinkStatus(now, l->status());  // battery, packet age, flags: once a second
  }
}

void LiveSession::Impl::monitorLoop() {
  std::unique_lock lk(monitorM);
  for (std::uint64_t tick = 0; !monitorStop; ++tick) {
    monitorCv.wait_for(lk, std::chrono::milliseconds(100), [this] { return monitorStop; });
    if (monitorStop) break;
    lk.unlock();
    checkErrors();
    feedRecorder(tick, monotonicSeconds());
    if (!statusObs.empty()) statusObs.notify(owner->status());
    lk.lock();
  }
}

// ---- stepped mode ----------------------------------------------------------

bool LiveSession::stepped() const { return impl_->opt.stepped; }

void LiveSession::Impl::advancePhysics(double target_s) {
  // 10 ms sub-steps, as the real-time simulator sources and server do.
  while (target_s - physicsNow_s > 1e-9) {
    const double h = std::min(0.01, target_s - physicsNow_s);
    sim->step(h);
    physicsNow_s += h;
  }
  physicsNow_s = std::max(physicsNow_s, target_s);
}

std::pair<bool, bool> LiveSession::Impl::linkContact() const {
  if (const auto l = control.link()) {
    const RobotStatus st = l->status();
    return {st.bumped, st.stalled};
  }
  return {false, false};
}

void LiveSession::Impl::processSteppedFrame() {
  const Frame frame = sim->renderFrame();  // simulated time, odometry pose: what a robot's camera gives
  const auto [bumped, stalled] = linkContact();
  pipeline->setRobotContact(bumped, stalled);
  {
    // A copy for this thread only when the parameters changed (a map copy per
    // frame was a measurable share of a 320x240 step).
    std::lock_guard lk(m);
    if (steppedParamsVersion != paramsVersion) steppedParams = params, steppedParamsVersion = paramsVersion;
  }
  const ParamValues& snapshot = steppedParams;
  std::string err;
  FrameResultPtr r;
  try {
    r = pipeline->process(frame, snapshot, &err);
  } catch (const std::exception& e) {
    err = std::string("pipeline error: ") + e.what();
  }
  bool report = false;
  {
    std::lock_guard lk(m);
    if (err != lastWorkerError) report = !(lastWorkerError = err).empty();
  }
  if (report) event(SessionEventKind::WorkerError, err);
  if (!r) return;
  ++steppedProcessed;
  onResult(r);
}

StepReport LiveSession::stepControlPeriod() {
  Impl& s = *impl_;
  if (!s.opt.stepped) throw std::logic_error("stepControlPeriod needs a session built with stepped = true");
  const double framePeriod = 1.0 / s.opt.fps, tickPeriod = 1.0 / s.opt.controlRate_hz;
  const double tTick = static_cast<double>(s.tickIndex) * tickPeriod;
  StepReport rep;
  for (;;) {
    const double tFrame = static_cast<double>(s.frameIndex) * framePeriod;
    if (tFrame > tTick + 1e-9) break;
    s.advancePhysics(tFrame);
    s.processSteppedFrame();
    ++s.frameIndex;
    ++rep.frames;
  }
  s.advancePhysics(tTick);
  rep.output = s.control.tick(tTick);
  s.feedRecorder(s.tickIndex / 2, tTick);  // link status once a simulated second at 20 Hz ticks
  if (s.server) {
    // Over ARCOS the command reaches the simulator when the loopback server
    // applies it (every 10 ms of wall time): give it that long. Not bit-exact.
    std::this_thread::sleep_for(std::chrono::milliseconds(12));
  }
  ++s.tickIndex;
  rep.t_s = tTick;
  rep.latest = latestResult();
  if (!s.statusObs.empty()) s.statusObs.notify(status());
  return rep;
}

// ---- observers and state ---------------------------------------------------

int LiveSession::addResultObserver(ResultObserver cb) {
  const int id = impl_->nextObserverId++;
  impl_->resultObs.add(id, std::move(cb));
  return id;
}
int LiveSession::addStatusObserver(StatusObserver cb) {
  const int id = impl_->nextObserverId++;
  impl_->statusObs.add(id, std::move(cb));
  return id;
}
int LiveSession::addEventObserver(EventObserver cb) {
  const int id = impl_->nextObserverId++;
  impl_->eventObs.add(id, std::move(cb));
  return id;
}
void LiveSession::removeObserver(int id) {
  impl_->resultObs.remove(id);
  impl_->statusObs.remove(id);
  impl_->eventObs.remove(id);
}

SessionStatus LiveSession::status() const {
  const Impl& s = *impl_;
  SessionStatus st;
  st.sourceDescription = sourceDescription();
  if (s.capture) {
    st.sourceError = s.capture->error();
    st.sourceFinished = s.capture->finished();
  }
  st.framesProcessed = processedCount();
  {
    std::lock_guard lk(s.m);
    st.workerError = s.lastWorkerError;
    st.linkDescription = s.linkDescription;
  }
  if (s.worker && st.workerError.empty()) st.workerError = s.worker->lastError();
  st.connecting = s.connecting;
  if (auto l = s.control.link()) {
    st.linkPresent = true;
    st.link = l->status();
  }
  st.output = s.control.lastOutput();
  st.mode = s.control.mode();
  st.estopped = s.control.estopped();
  if (s.sim) {
    st.simulated = true;
    st.robotRadius_m = s.sim->scenario().robot.radius_m;
    st.collisions = s.sim->collisions();
    st.inCollision = s.sim->inCollision();
    st.simTime_s = s.sim->time_s();
  }
  return st;
}

FrameResultPtr LiveSession::latestResult() const {
  std::lock_guard lk(impl_->m);
  return impl_->latest;
}
const CameraModel& LiveSession::camera() const { return impl_->camera; }
const ParamValues& LiveSession::initialParams() const { return impl_->initialParams; }
ParamValues LiveSession::params() const {
  if (impl_->worker) return impl_->worker->params();
  std::lock_guard lk(impl_->m);
  return impl_->params;
}
void LiveSession::setParams(const ParamValues& p) {
  if (impl_->worker) impl_->worker->setParams(p);
  {
    std::lock_guard lk(impl_->m);
    impl_->params = p;
    ++impl_->paramsVersion;
  }
  if (auto rec = impl_->activeRecorder()) rec->paramsChanged(monotonicSeconds(), p);
  if (impl_->replay) impl_->replay->refresh();  // a paused frame shows the new parameters
}
ControlLoop& LiveSession::control() { return impl_->control; }
PipelineWorker* LiveSession::worker() { return impl_->worker.get(); }
std::uint64_t LiveSession::processedCount() const {
  return impl_->worker ? impl_->worker->processedCount() : impl_->steppedProcessed;
}
std::shared_ptr<RobotLink> LiveSession::link() const { return impl_->control.link(); }
std::string LiveSession::linkDescription() const {
  std::lock_guard lk(impl_->m);
  return impl_->linkDescription;
}
std::string LiveSession::sourceDescription() const {
  if (impl_->capture) return impl_->capture->source().description();
  return impl_->sim ? "simulator (stepped): " + impl_->sim->scenario().name : std::string();
}
std::shared_ptr<sim::Simulation> LiveSession::simulation() const { return impl_->sim; }

// ---- recording ---------------------------------------------------------------

std::string LiveSession::startRecording(const std::string& dir) {
  Impl& s = *impl_;
  std::lock_guard lk(s.recM);
  if (s.recorder) return "already recording into '" + s.recorder->dir() + "'";
  RecorderOptions ro;
  ro.sourceDescription = sourceDescription();
  if (s.opt.stepped) {
    ro.t0_s = 0;  // frames, commands and odometry carry simulated seconds
    ro.waitWhenFull = true;
  }
  std::string error;
  auto rec = Recorder::open(dir, s.camera, params(), ro, error);
  if (!rec) return error;
  s.recorder = std::move(rec);
  return {};
}

std::optional<RecorderStats> LiveSession::stopRecording() {
  std::shared_ptr<Recorder> rec;
  {
    std::lock_guard lk(impl_->recM);
    rec.swap(impl_->recorder);
  }
  if (!rec) return std::nullopt;
  return rec->stop();  // drains the queue; observers holding a copy only add to a stopped recorder
}

std::optional<RecorderStats> LiveSession::recordingStats() const {
  if (auto rec = impl_->activeRecorder()) return rec->stats();
  return std::nullopt;
}

ReplaySource* LiveSession::replay() const { return impl_->replay; }
const std::vector<std::string>& LiveSession::warnings() const { return impl_->warnings; }

// ---- robot link --------------------------------------------------------------

void LiveSession::connectRobot(const std::string& uri, const std::string& protocol) {
  Impl& s = *impl_;
  s.joinConnect();
  s.connecting = true;
  s.connectThread = std::thread([this, &s, uri, protocol] {
    std::string error, desc;
    std::shared_ptr<RobotLink> link;
    if (protocol == "simulator") {
      if (!s.sim) error = "there is no simulator in this session (the frames come from " + sourceDescription() + ")";
      else link = s.makeSimulatorLink(error);
      desc = linkDescription();
    } else if (auto p = robot::parseProtocol(protocol)) {
      link = robot::makeRobotLink(uri, *p, {}, {}, error);
      if (link && !link->connect(error)) link.reset();
      desc = protocol + " " + uri;
    } else {
      error = "unknown protocol '" + protocol + "' (arcos, line, rosbridge)";
    }
    if (link) {
      if (auto old = s.control.link(); old && old != link) old->disconnect();
      s.control.setLink(link);
      std::lock_guard lk(s.m);
      s.linkDescription = desc;
    }
    s.connecting = false;
    s.event(SessionEventKind::LinkChanged, error);
  });
}

void LiveSession::disconnectRobot() {
  Impl& s = *impl_;
  s.joinConnect();
  if (auto l = s.control.link()) l->disconnect();
  s.control.setLink(nullptr);
  {
    std::lock_guard lk(s.m);
    s.linkDescription = "none";
  }
  s.event(SessionEventKind::LinkChanged, {});
}

}  // namespace sightline::session
