#pragma once
// One running Sightline: frame source (simulator by default), capture thread,
// pipeline worker, control loop and robot link, wired together. The GUI reads
// results through `receiver()` and sends commands through `control()`.
#include <memory>
#include <string>
#include <vector>

#include <QObject>
#include <thread>

#include "sightline/pipeline/control_loop.hpp"
#include "sightline/pipeline/pipeline.hpp"

namespace sightline::sim {
class Simulation;
class ArcosSimServer;
}

namespace sightline::gui {

class ResultReceiver;

struct SessionOptions {
  std::string scenario;    // built-in name or JSON file; "" = the first built-in scenario
  std::string source;      // frame source spec instead of the simulator ("" = simulator)
  std::string cameraFile;  // camera YAML ("" = the source's own camera or a default)
  std::string preset;      // JSON preset ("" = defaults)
  std::string floorModel;  // colour floor model from `sightline-cli learn-floor` ("" = learn at run time)
  std::vector<std::string> assignments;  // "key=value" overrides applied after the preset
  double fps = 30.0;       // simulator frame rate
  int guiPeriod_ms = 33;   // coalescing period of results shown
  // How the GUI drives the simulated robot: "arcos" = through the real ARCOS
  // client over loopback to the simulator's ARCOS server (the path a real robot
  // takes, issue 3); "direct" = in-process, no network.
  std::string simLink = "arcos";
  int arcosPort = 0;       // 0 = any free loopback port
};

class Session : public QObject {
  Q_OBJECT
 public:
  // Builds everything (does not start threads). nullptr and `error` on bad options.
  static std::unique_ptr<Session> create(const SessionOptions& opt, std::string& error);
  ~Session() override;  // stops and joins all threads

  void start();
  void stop();

  const CameraModel& camera() const { return camera_; }
  const ParamTable& paramTable() const { return builtinParamTable(); }
  const ParamValues& initialParams() const { return initialParams_; }
  PipelineWorker& worker() { return *worker_; }
  ControlLoop& control() { return control_; }
  ResultReceiver& receiver() { return *receiver_; }
  std::shared_ptr<RobotLink> link() const { return control_.link(); }
  sim::Simulation* simulation() const { return sim_.get(); }  // nullptr if not simulating
  double robotRadius_m() const;
  std::string sourceDescription() const;
  std::string captureError() const;
  // "loopback ARCOS tcp://127.0.0.1:N", "in-process simulator", "none".
  std::string linkDescription() const { return linkDescription_; }

  // Replace the robot link in the background (connect may take seconds);
  // emits linkChanged with an empty error on success. protocol: arcos|line|rosbridge,
  // or "simulator" for the session's own simulated robot.
  void connectRobot(const std::string& uri, const std::string& protocol);
  void disconnectRobot();

 signals:
  void linkChanged(const QString& error);

 private:
  Session() = default;
  std::shared_ptr<RobotLink> makeSimulatorLink(std::string& error);
  void joinConnect();
  std::shared_ptr<sim::Simulation> sim_;
  std::unique_ptr<sim::ArcosSimServer> server_;
  std::string simLinkKind_, linkDescription_ = "none";
  int arcosPort_ = 0;
  std::thread connectThread_;
  CameraModel camera_;
  ParamValues initialParams_;
  std::unique_ptr<CaptureThread> capture_;
  std::unique_ptr<PipelineWorker> worker_;
  ControlLoop control_;
  ResultReceiver* receiver_ = nullptr;
  bool started_ = false;
};

}  // namespace sightline::gui
