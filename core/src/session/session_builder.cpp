// LiveSession::create: turns options (scenario or source spec, camera file,
// preset, --set assignments, floor model, simulator link) into a wired session.
// Lives above pipeline because it knows the simulator.
#include <cmath>
#include <filesystem>

#include "session_impl.hpp"
#include "sightline/robot/link_factory.hpp"
#include "sightline/sim/direct_link.hpp"
#include "sightline/sim/sim_frame_source.hpp"

namespace sightline::session {
namespace {

// The same camera at another resolution: intrinsics scaled about the pixel
// grid (pixel centres at integer coordinates), distortion and mount unchanged.
CameraModel resizedCamera(const CameraModel& c, int width, int height) {
  CameraModel out = c;
  const double sx = static_cast<double>(width) / c.width, sy = static_cast<double>(height) / c.height;
  out.width = width;
  out.height = height;
  out.fx = c.fx * sx;
  out.fy = c.fy * sy;
  out.cx = (c.cx + 0.5) * sx - 0.5;
  out.cy = (c.cy + 0.5) * sy - 0.5;
  return out;
}

// "what 'name': error", unless the error names `name` already (no "source 'X': no such source 'X'").
std::string named(const std::string& what, const std::string& name, const std::string& error) {
  if (error.find("'" + name + "'") != std::string::npos) return error;
  return what + " '" + name + "': " + error;
}

bool loadParams(const SessionOptions& opt, ParamValues& params, std::string& error) {
  params = ParamValues(&builtinParamTable());
  if (!opt.preset.empty()) {
    const std::string err = params.loadPreset(opt.preset);
    if (!err.empty()) {
      error = named("preset", opt.preset, err);
      return false;
    }
  }
  for (const auto& a : opt.assignments) {
    const std::string err = params.applyAssignment(a);
    if (!err.empty()) {
      error = "--set " + a + ": " + err;
      return false;
    }
  }
  return true;
}

// The simulation of the options' scenario; nullptr and `error` on a bad one.
std::shared_ptr<sim::Simulation> makeSimulation(const SessionOptions& opt, std::string& error) {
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
    error = named("scenario", name, error);
    return nullptr;
  }
  if (opt.width != 0 || opt.height != 0) {
    if (opt.width < 32 || opt.height < 24 || opt.width > 4096 || opt.height > 4096) {
      error = "camera size " + std::to_string(opt.width) + "x" + std::to_string(opt.height) +
              " is out of range (32x24 to 4096x4096)";
      return nullptr;
    }
    sc->camera = resizedCamera(sc->camera, opt.width, opt.height);
  }
  return std::make_shared<sim::Simulation>(*sc, opt.seed);
}

// The options a session cannot start with; empty when they are usable.
std::string optionsError(const SessionOptions& opt) {
  if (opt.simLink != "arcos" && opt.simLink != "direct")
    return "simulator link must be arcos or direct, not '" + opt.simLink + "'";
  if (!(opt.fps >= 1.0 && opt.fps <= 1000.0)) return "frame rate must be between 1 and 1000 frames per second";
  if (!(opt.controlRate_hz >= 1.0 && opt.controlRate_hz <= 1000.0)) return "control rate must be between 1 and 1000 Hz";
  if (opt.stepped && !opt.source.empty())
    return "stepped (simulated-time) mode needs the simulator, not the source '" + opt.source + "'";
  return {};
}

}  // namespace

std::unique_ptr<LiveSession> LiveSession::create(const SessionOptions& opt, std::string& error) {
  if (error = optionsError(opt); !error.empty()) return nullptr;
  auto impl = std::make_unique<Impl>(opt);
  Impl& s = *impl;
  std::unique_ptr<FrameSource> source = s.openSource(error);
  if (!source && !s.sim) return nullptr;
  if (!s.resolveCamera(source.get(), error)) return nullptr;
  if (!loadParams(opt, s.initialParams, error)) return nullptr;
  s.params = s.initialParams;
  std::optional<ColourFloorModel> floor;
  if (!opt.floorModel.empty()) {
    ColourFloorModel model;
    const std::string err = model.load(opt.floorModel);
    if (!err.empty()) {
      error = named("floor model", opt.floorModel, err);
      return nullptr;
    }
    floor = model;
  }
  Impl* self = impl.get();
  if (opt.stepped) {
    s.pipeline = std::make_unique<Pipeline>(s.camera);
    if (floor) s.pipeline->setFloorModel(*floor);
  } else {
    s.capture = std::make_unique<CaptureThread>(std::move(source));
    s.worker = std::make_unique<PipelineWorker>(s.camera, s.initialParams);
    if (floor) s.worker->setFloorModel(*floor);
    s.worker->setOnResult([self](FrameResultPtr r) { self->onResult(r); });
    // Frames from cameras and videos carry no pose: take the link's odometry at
    // each frame's capture time (the simulator's frames bring their own).
    s.worker->setOdometryLookup([self](double t_s) -> std::optional<Pose2D> {
      if (auto o = self->control.odometryAt(t_s)) return o->pose;
      return std::nullopt;
    });
    // The link's bump / stall flags reach the planner with each frame (it remembers the contact).
    s.worker->setContactLookup([self] { return self->linkContact(); });
    // After a seek the previous frame is not the one before: forget the history.
    if (s.replay) s.replay->setOnDiscontinuity([self] { self->worker->requestReset(); });
  }
  if (s.sim) {
    auto link = s.makeSimulatorLink(error);
    if (!link) return nullptr;
    s.control.setLink(link);
  }
  std::unique_ptr<LiveSession> session(new LiveSession(std::move(impl)));
  if (!opt.recordDir.empty()) {
    if (std::string err = session->startRecording(opt.recordDir); !err.empty()) {
      error = err;
      return nullptr;
    }
  }
  return session;
}

// The frame source: the simulator (made here), a recording or image folder, a camera or a video.
std::unique_ptr<FrameSource> LiveSession::Impl::openSource(std::string& error) {
  std::unique_ptr<FrameSource> source;
  const bool simulate = opt.source.empty();
  if (simulate) {
    sim = makeSimulation(opt, error);
    if (!sim) return nullptr;
    // With the ARCOS server in real time, the server steps the physics; in-process,
    // the frame source does; in stepped mode, the session itself.
    if (!opt.stepped) source = sim::openSimulatorSource(sim, opt.fps, opt.simLink == "direct");
  } else {
    // "sim:NAME" is a self-stepping simulator with no robot link (a moving picture).
    if (opt.source.rfind("sim:", 0) == 0) {
      source = sim::openSimulatorSpec(opt.source, error);
    } else if (std::error_code ec; std::filesystem::is_directory(opt.source, ec)) {
      // A recording, or a plain image folder: both play with the timeline, never dropping a frame.
      auto rs = isRecordingFolder(opt.source) ? ReplaySource::open(opt.source, error)
                                              : ReplaySource::openImageFolder(opt.source, error);
      if (rs) {
        replay = rs.get();  // owned by the capture thread, which lives as long as the session
        if (!rs->recording().warning.empty()) warnings.push_back(rs->recording().warning);
        source = std::move(rs);
      }
    } else {
      source = openFrameSource(opt.source, error);
    }
    if (!source) {
      error = named("source", opt.source, error);
      return nullptr;
    }
  }
  return source;
}

// The camera model: the camera file, else the simulator's or the source's, else a default with a warning.
bool LiveSession::Impl::resolveCamera(const FrameSource* source, std::string& error) {
  if (!opt.cameraFile.empty()) {
    const CameraFileResult cf = readCameraFile(opt.cameraFile);
    if (!cf.camera) {
      error = named("camera file", opt.cameraFile, cf.error);
      return false;
    }
    camera = *cf.camera;
  } else if (sim) {
    camera = sim->camera();
  } else if (auto cam = source->camera()) {
    camera = *cam;
  } else {
    warnings.push_back("no camera file given (--camera): a default camera model (" + std::to_string(camera.width) + "x" +
                       std::to_string(camera.height) +
                       ", default mount) is used, so ranges are only rough; pass the camera's calibration file");
  }
  return true;
}

std::shared_ptr<RobotLink> LiveSession::Impl::makeSimulatorLink(std::string& error) {
  if (opt.simLink == "arcos") {
    if (!server) {
      sim::ArcosServerConfig cfg;
      cfg.port = static_cast<std::uint16_t>(opt.arcosPort);
      cfg.stepPhysics = !opt.stepped;  // stepped: the session steps the physics in simulated time
      server = std::make_unique<sim::ArcosSimServer>(sim, cfg);
      if (!server->start(error)) {
        error = "simulator ARCOS server: " + error;
        server.reset();
        return nullptr;
      }
    }
    std::shared_ptr<RobotLink> link = robot::makeRobotLink(server->uri(), robot::Protocol::Arcos, {}, {}, error);
    if (!link || !link->connect(error)) {
      error = "ARCOS link to the simulator (" + server->uri() + "): " + error;
      return nullptr;
    }
    std::lock_guard lk(m);
    linkDescription = "loopback ARCOS " + server->uri();
    return link;
  }
  auto link = std::make_shared<sim::DirectSimLink>(sim);
  if (!link->connect(error)) return nullptr;
  std::lock_guard lk(m);
  linkDescription = "in-process simulator";
  return link;
}

}  // namespace sightline::session
