#pragma once
// One running Sightline without Qt: a frame source (the simulator by default),
// the capture thread and pipeline worker, the robot link, the ControlLoop with
// its Arbiter, and an optional simulator. The GUI wraps it in a thin Qt adapter
// (widgets/session.hpp); `sightline-cli run` drives it in stepped mode.
//
// Two ways to run:
//  - threaded (start/stop): capture thread, pipeline worker, 20 Hz control
//    thread and a 10 Hz monitor that reports errors and status, all real time;
//  - stepped (SessionOptions::stepped, stepControlPeriod): no threads, no
//    sleeping. Simulated time advances event by event: physics in 10 ms
//    sub-steps, a camera frame every 1/fps s run synchronously through the
//    pipeline, a control tick every 1/20 s. Deterministic for a seed with the
//    direct link (with the ARCOS link the command reaches the simulator when
//    the loopback server gets it, in wall time: not reproducible bit for bit).
//
// The simulator's ground truth never reaches perception or control: they see
// the rendered frames (with the noisy odometry pose) and the link's odometry.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sightline/pipeline/control_loop.hpp"
#include "sightline/pipeline/pipeline.hpp"
#include "sightline/session/recorder.hpp"

namespace sightline::sim {
class Simulation;
}

namespace sightline::session {

class ReplaySource;

struct SessionOptions {
  std::string scenario;    // built-in name or JSON file; "" = the first built-in scenario
  std::string source;      // frame source spec instead of the simulator ("" = simulator; "sim:NAME" too;
                           // a recording or an image folder plays with a ReplaySource)
  std::string cameraFile;  // camera YAML ("" = the source's own camera or a default)
  std::string preset;      // JSON preset ("" = defaults)
  std::string floorModel;  // colour floor model from `sightline-cli learn-floor` ("" = learn at run time)
  std::vector<std::string> assignments;  // "key=value" overrides applied after the preset
  double fps = 30.0;       // simulator frame rate (simulated seconds in stepped mode)
  double controlRate_hz = 20.0;
  // How the simulated robot is driven: "arcos" = through the ARCOS client over
  // loopback to the simulator's ARCOS server (the path a real robot takes);
  // "direct" = in-process, no network.
  std::string simLink = "arcos";
  int arcosPort = 0;          // 0 = any free loopback port
  std::uint64_t seed = 1;     // simulator noise (odometry, sensor) sequence
  int width = 0, height = 0;  // simulated camera size (0 = the scenario's); intrinsics scaled
  bool stepped = false;       // simulated time, no threads (see above)
  std::string recordDir;      // record from the start into this folder (startRecording); "" = not
};

// A snapshot of everything a status bar shows; cheap enough to poll at 10 Hz.
struct SessionStatus {
  std::string sourceDescription;
  std::string sourceError;    // last capture error ("" = none)
  bool sourceFinished = false;
  std::string workerError;    // last pipeline error ("" = none)
  std::uint64_t framesProcessed = 0;
  bool linkPresent = false;
  bool connecting = false;    // a connectRobot() is in progress
  std::string linkDescription = "none";
  RobotStatus link;           // meaningful when linkPresent
  ArbiterOutput output;       // the command last sent
  DriveMode mode = DriveMode::Manual;
  bool estopped = false;
  // The simulator, when there is one (what a real robot would not tell us is
  // here only for display: collision count and simulated time).
  bool simulated = false;
  double robotRadius_m = 0.12;
  int collisions = -1;        // -1 = no simulator
  bool inCollision = false;
  double simTime_s = 0;
};

enum class SessionEventKind { SourceError, SourceEnded, WorkerError, LinkChanged };
struct SessionEvent {
  SessionEventKind kind;
  std::string message;  // the error; for LinkChanged "" means connected/disconnected fine
};
const char* toString(SessionEventKind k);

// What one stepped control period did.
struct StepReport {
  double t_s = 0;           // simulated time of the control tick
  ArbiterOutput output;     // the command sent at that tick
  int frames = 0;           // frames processed in the period
  FrameResultPtr latest;    // newest result (may be from an earlier period)
};

class LiveSession {
 public:
  using ResultObserver = std::function<void(const FrameResultPtr&)>;
  using StatusObserver = std::function<void(const SessionStatus&)>;
  using EventObserver = std::function<void(const SessionEvent&)>;

  // Builds everything (no threads started). nullptr and `error` on bad options.
  static std::unique_ptr<LiveSession> create(const SessionOptions& opt, std::string& error);
  ~LiveSession();  // stops, joins, disconnects the link, stops the simulator's server
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  // Threaded mode. Joins are bounded by the source's own blocking read (one
  // frame period for the simulator). No-ops in stepped mode.
  void start();
  void stop();
  bool running() const;

  // Stepped mode: advance simulated time to the next control tick (frames due
  // before it are rendered and processed first). Throws std::logic_error in
  // threaded mode.
  StepReport stepControlPeriod();
  bool stepped() const;

  // Observers: called on the producing thread (worker, monitor, connect thread,
  // or the stepping caller); must be quick and thread-safe. Results: every
  // result as produced (an adapter keeps the newest: latest wins). Status: 10 Hz
  // in threaded mode, after each stepped period. The id removes it again.
  int addResultObserver(ResultObserver cb);
  int addStatusObserver(StatusObserver cb);
  int addEventObserver(EventObserver cb);
  void removeObserver(int id);

  SessionStatus status() const;
  FrameResultPtr latestResult() const;
  const CameraModel& camera() const;
  const ParamTable& paramTable() const { return builtinParamTable(); }
  const ParamValues& initialParams() const;
  ParamValues params() const;
  void setParams(const ParamValues& p);  // applied to the next frame
  ControlLoop& control();
  PipelineWorker* worker();  // nullptr in stepped mode
  std::uint64_t processedCount() const;
  std::shared_ptr<RobotLink> link() const;
  std::string linkDescription() const;
  std::string sourceDescription() const;
  // The simulator (nullptr when the frames come from elsewhere). For the
  // owner's evaluation and tests only: perception and control never see it.
  std::shared_ptr<sim::Simulation> simulation() const;

  // Replace the robot link in the background (connect may take seconds); an
  // event LinkChanged follows ("" on success). protocol: arcos|line|rosbridge,
  // or "simulator" for the session's own simulated robot.
  void connectRobot(const std::string& uri, const std::string& protocol);
  void disconnectRobot();

  // Recording (session/recorder.hpp) of the frames processed, the commands
  // sent, the link's odometry / status / events and each parameter change.
  // "" on success, else why not (already recording, a folder that holds one).
  std::string startRecording(const std::string& dir);
  std::optional<RecorderStats> stopRecording();           // nullopt if not recording
  std::optional<RecorderStats> recordingStats() const;   // nullopt if not recording
  // The recording (or image folder) being played (nullptr for other sources).
  // Seeks reset the pipeline's history; a parameter change on a paused
  // frame processes that frame again.
  ReplaySource* replay() const;
  // Notices from start-up the user should see (e.g. a default camera model).
  const std::vector<std::string>& warnings() const;

  struct Impl;

 private:
  explicit LiveSession(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::session
