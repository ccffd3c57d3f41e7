#include "sightline/widgets/session.hpp"

#include "sightline/sim/simulation.hpp"
#include "sightline/sim/world.hpp"
#include "sightline/widgets/result_receiver.hpp"

#if __has_include("sightline/sim/direct_link.hpp")
#include "sightline/sim/direct_link.hpp"
#define SIGHTLINE_HAVE_DIRECT_LINK 1
#endif

namespace sightline::gui {

namespace {
#ifndef SIGHTLINE_HAVE_DIRECT_LINK
// Stand-in until sim::DirectSimLink lands: forwards velocity to the simulation.
class InProcessSimLink final : public RobotLink {
 public:
  explicit InProcessSimLink(std::shared_ptr<sim::Simulation> s) : sim_(std::move(s)) {}
  bool connect(std::string&) override { return true; }
  void disconnect() override { sim_->setCommand({}); }
  void sendVelocity(const Twist& cmd) override { sim_->setCommand(cmd); }
  std::optional<Odometry> latestOdometry() const override { return sim_->odometry(); }
  RobotStatus status() const override {
    RobotStatus s;
    s.state = LinkState::Connected;
    s.robotName = "sightline-sim (in-process)";
    s.lastPacketAge_s = 0;
    s.motorsEnabled = true;
    s.collisions = sim_->collisions();
    s.odometryStale = false;
    return s;
  }

 private:
  std::shared_ptr<sim::Simulation> sim_;
};
#endif

std::shared_ptr<RobotLink> makeSimLink(const std::shared_ptr<sim::Simulation>& s) {
#ifdef SIGHTLINE_HAVE_DIRECT_LINK
  return std::make_shared<sim::DirectSimLink>(s);
#else
  return std::make_shared<InProcessSimLink>(s);
#endif
}
}  // namespace

std::unique_ptr<Session> Session::create(const SessionOptions& opt, std::string& error) {
  std::unique_ptr<Session> s(new Session());
  std::unique_ptr<FrameSource> source;
  if (opt.source.empty()) {
    std::string name = opt.scenario;
    if (name.empty()) {
      const auto names = sim::builtinScenarioNames();
      if (names.empty()) {
        error = "the simulator has no built-in scenario";
        return nullptr;
      }
      name = names.front();
    }
    auto sc = sim::loadScenario(name, error);
    if (!sc) {
      error = "scenario '" + name + "': " + error;
      return nullptr;
    }
    s->sim_ = std::make_shared<sim::Simulation>(*sc);
    source = openSimulator(s->sim_, opt.fps, true);
  } else {
    source = openFrameSource(opt.source, error);
    if (!source) {
      error = "source '" + opt.source + "': " + error;
      return nullptr;
    }
  }
  if (!opt.cameraFile.empty()) {
    const CameraFileResult cf = readCameraFile(opt.cameraFile);
    if (!cf.camera) {
      error = "camera file '" + opt.cameraFile + "': " + cf.error;
      return nullptr;
    }
    s->camera_ = *cf.camera;
  } else if (auto cam = source->camera()) {
    s->camera_ = *cam;
  }
  s->initialParams_ = ParamValues(&builtinParamTable());
  if (!opt.preset.empty()) {
    const std::string err = s->initialParams_.loadPreset(opt.preset);
    if (!err.empty()) {
      error = "preset '" + opt.preset + "': " + err;
      return nullptr;
    }
  }
  for (const auto& a : opt.assignments) {
    const std::string err = s->initialParams_.applyAssignment(a);
    if (!err.empty()) {
      error = "--set " + a + ": " + err;
      return nullptr;
    }
  }
  s->capture_ = std::make_unique<CaptureThread>(std::move(source));
  s->worker_ = std::make_unique<PipelineWorker>(s->camera_, s->initialParams_);
  s->receiver_ = new ResultReceiver(opt.guiPeriod_ms, s.get());
  Session* self = s.get();
  s->worker_->setOnResult([self](FrameResultPtr r) {
    // Worker thread: feed the control loop, then hand the newest result to the GUI.
    self->control_.perceptionResult(*r);
    self->receiver_->offer(std::move(r));
  });
  if (s->sim_) {
    auto link = makeSimLink(s->sim_);
    std::string err;
    if (!link->connect(err)) {
      error = "simulated robot link: " + err;
      return nullptr;
    }
    s->control_.setLink(link);
  }
  return s;
}

Session::~Session() { stop(); }

void Session::start() {
  if (started_) return;
  started_ = true;
  capture_->start();
  worker_->start(capture_.get());
  control_.start();
}

void Session::stop() {
  if (!started_) return;
  started_ = false;
  control_.stop();  // sends a zero command
  worker_->stop();
  capture_->stop();
  if (auto l = control_.link()) l->disconnect();
}

double Session::robotRadius_m() const { return sim_ ? sim_->scenario().robot.radius_m : 0.12; }

std::string Session::sourceDescription() const { return capture_ ? capture_->source().description() : std::string(); }

std::string Session::captureError() const { return capture_ ? capture_->error() : std::string(); }

}  // namespace sightline::gui
