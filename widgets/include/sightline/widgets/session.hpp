#pragma once
// The GUI's view of one running Sightline: a thin Qt adapter over the Qt-free
// session::LiveSession (core). Results reach the GUI thread through
// `receiver()` (coalesced, latest wins); errors of the source and the pipeline
// and link changes arrive as queued signals; status() is the newest snapshot
// the session published. Commands go through `control()`.
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <QObject>

#include "sightline/session/live_session.hpp"

namespace sightline::gui {

class ResultReceiver;

struct SessionOptions : session::SessionOptions {
  int guiPeriod_ms = 33;  // coalescing period of results shown
};

class Session : public QObject {
  Q_OBJECT
 public:
  // Builds everything (does not start threads). nullptr and `error` on bad options.
  static std::unique_ptr<Session> create(const SessionOptions& opt, std::string& error);
  ~Session() override;  // stops and joins all threads

  void start() { live_->start(); }
  void stop() { live_->stop(); }

  session::LiveSession& live() { return *live_; }
  const CameraModel& camera() const { return live_->camera(); }
  const ParamTable& paramTable() const { return live_->paramTable(); }
  const ParamValues& initialParams() const { return live_->initialParams(); }
  PipelineWorker& worker() { return *live_->worker(); }
  ControlLoop& control() { return live_->control(); }
  ResultReceiver& receiver() { return *receiver_; }
  std::shared_ptr<RobotLink> link() const { return live_->link(); }
  // The simulator for tests and tools (nullptr if not simulating); the widgets
  // themselves read only status().
  sim::Simulation* simulation() const { return live_->simulation().get(); }
  double robotRadius_m() const { return live_->status().robotRadius_m; }
  std::string sourceDescription() const { return live_->sourceDescription(); }
  // The newest source or pipeline error ("" = none).
  std::string captureError() const;
  // "loopback ARCOS tcp://127.0.0.1:N", "in-process simulator", "none".
  std::string linkDescription() const { return live_->linkDescription(); }
  // The newest status the session published (10 Hz); status() itself if none yet.
  session::SessionStatus status() const;

  // Replace the robot link in the background; linkChanged follows (empty error = success).
  // protocol: arcos|line|rosbridge, or "simulator" for the session's own simulated robot.
  void connectRobot(const std::string& uri, const std::string& protocol) { live_->connectRobot(uri, protocol); }
  void disconnectRobot() { live_->disconnectRobot(); }

 signals:
  void linkChanged(const QString& error);
  // The frame source or the pipeline failed (or the source ended): the message says what.
  void sessionError(const QString& message);

 private:
  Session() = default;
  std::unique_ptr<session::LiveSession> live_;
  ResultReceiver* receiver_ = nullptr;
  mutable std::mutex m_;
  std::optional<session::SessionStatus> status_;
  std::string lastError_;
};

}  // namespace sightline::gui
