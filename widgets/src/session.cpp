#include "sightline/widgets/session.hpp"

#include "sightline/perception/detectors.hpp"

#include "sightline/sim/simulation.hpp"
#include "sightline/sim/world.hpp"
#include "sightline/widgets/result_receiver.hpp"

#include "sightline/robot/link_factory.hpp"
#include "sightline/sim/arcos_server.hpp"
#include "sightline/sim/direct_link.hpp"
#include "sightline/sim/sim_frame_source.hpp"

namespace sightline::gui {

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
    if (opt.simLink != "arcos" && opt.simLink != "direct") {
      error = "simulator link must be arcos or direct, not '" + opt.simLink + "'";
      return nullptr;
    }
    s->simLinkKind_ = opt.simLink;
    s->arcosPort_ = opt.arcosPort;
    // With the ARCOS server, the server steps the physics; in-process, the frame source does.
    source = sim::openSimulatorSource(s->sim_, opt.fps, opt.simLink == "direct");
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
  if (!opt.floorModel.empty()) {
    ColourFloorModel model;
    const std::string err = model.load(opt.floorModel);
    if (!err.empty()) {
      error = err;
      return nullptr;
    }
    s->worker_->setFloorModel(model);
  }
  s->receiver_ = new ResultReceiver(opt.guiPeriod_ms, s.get());
  Session* self = s.get();
  s->worker_->setOnResult([self](FrameResultPtr r) {
    // Worker thread: feed the control loop, then hand the newest result to the GUI.
    self->control_.perceptionResult(*r);
    self->receiver_->offer(std::move(r));
  });
  // Frames from cameras and videos carry no pose: take the link's odometry at
  // each frame's capture time (the simulator's frames bring their own).
  s->worker_->setOdometryLookup([self](double t_s) -> std::optional<Pose2D> {
    if (auto o = self->control_.odometryAt(t_s)) return o->pose;
    return std::nullopt;
  });
  if (s->sim_) {
    auto link = s->makeSimulatorLink(error);
    if (!link) return nullptr;
    s->control_.setLink(link);
  }
  return s;
}

std::shared_ptr<RobotLink> Session::makeSimulatorLink(std::string& error) {
  if (simLinkKind_ == "arcos") {
    if (!server_) {
      sim::ArcosServerConfig cfg;
      cfg.port = static_cast<std::uint16_t>(arcosPort_);
      server_ = std::make_unique<sim::ArcosSimServer>(sim_, cfg);
      if (!server_->start(error)) {
        error = "simulator ARCOS server: " + error;
        server_.reset();
        return nullptr;
      }
    }
    std::shared_ptr<RobotLink> link =
        robot::makeRobotLink(server_->uri(), robot::Protocol::Arcos, {}, {}, error);
    if (!link || !link->connect(error)) {
      error = "ARCOS link to the simulator (" + server_->uri() + "): " + error;
      return nullptr;
    }
    linkDescription_ = "loopback ARCOS " + server_->uri();
    return link;
  }
  auto link = std::make_shared<sim::DirectSimLink>(sim_);
  if (!link->connect(error)) return nullptr;
  linkDescription_ = "in-process simulator";
  return link;
}

void Session::joinConnect() {
  if (connectThread_.joinable()) connectThread_.join();
}

void Session::connectRobot(const std::string& uri, const std::string& protocol) {
  joinConnect();
  connectThread_ = std::thread([this, uri, protocol] {
    std::string error;
    std::shared_ptr<RobotLink> link;
    std::string desc;
    if (protocol == "simulator") {
      if (!sim_) error = "there is no simulator in this session (the frames come from " + sourceDescription() + ")";
      else link = makeSimulatorLink(error);
      desc = linkDescription_;
    } else if (auto p = robot::parseProtocol(protocol)) {
      link = robot::makeRobotLink(uri, *p, {}, {}, error);
      if (link && !link->connect(error)) link.reset();
      desc = protocol + " " + uri;
    } else {
      error = "unknown protocol '" + protocol + "' (arcos, line, rosbridge)";
    }
    if (link) {
      if (auto old = control_.link(); old && old != link) old->disconnect();
      control_.setLink(link);
      linkDescription_ = desc;
    }
    QMetaObject::invokeMethod(this, [this, error] { emit linkChanged(QString::fromStdString(error)); },
                              Qt::QueuedConnection);
  });
}

void Session::disconnectRobot() {
  joinConnect();
  if (auto l = control_.link()) l->disconnect();
  control_.setLink(nullptr);
  linkDescription_ = "none";
  emit linkChanged({});
}

Session::~Session() {
  joinConnect();
  stop();
  if (auto l = control_.link()) l->disconnect();
  if (server_) server_->stop();
}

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
}

double Session::robotRadius_m() const { return sim_ ? sim_->scenario().robot.radius_m : 0.12; }

std::string Session::sourceDescription() const { return capture_ ? capture_->source().description() : std::string(); }

std::string Session::captureError() const { return capture_ ? capture_->error() : std::string(); }

}  // namespace sightline::gui
