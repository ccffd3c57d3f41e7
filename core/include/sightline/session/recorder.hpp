#pragma once
// Records a running session to a folder in the layout of `sightline-cli
// render`'s output, so that `process --poses` and the replay source read it:
//
//   images/000000.png ...   the input frames as captured (BGR PNG)
//   camera.yaml             the session's camera model
//   poses.csv               frame,t_s,x_m,y_m,theta_rad (odometry at capture)
//   commands.csv            t_s,v,w,source (the command sent, and why)
//   link.jsonl              one JSON object a line: odometry, battery, link events
//   params.json             the starting parameters and each change with its time
//   recording.json          what was recorded (written when recording stops)
//
// Times are seconds since the recording started. Every add* call is
// non-blocking: items go to a bounded queue drained by the recorder's own
// writer thread; when the queue is full the item is dropped and counted here,
// so the pipeline never waits for the disk. Crash-safe: each CSV / JSONL row
// is flushed to the kernel as it is written, an image appears under its final
// name only once complete (temp file + rename), its pose row is written first,
// and params.json is replaced atomically — after kill -9 everything but the
// rows still queued (well under a second) is readable.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"
#include "sightline/geometry/camera_model.hpp"
#include "sightline/pipeline/frame_result.hpp"
#include "sightline/robot/robot_link.hpp"

namespace sightline::session {

struct RecorderOptions {
  std::size_t maxQueuedFrames = 16;   // frames waiting for the PNG encoder
  std::size_t maxQueuedRows = 4096;   // command / link / parameter rows waiting
  std::string sourceDescription;      // written to recording.json
  // Time zero of the recording's t_s columns; NaN = monotonicSeconds() at open.
  // A simulated-time session gives 0 (its frames carry simulated seconds).
  double t0_s = std::numeric_limits<double>::quiet_NaN();
  // Simulated time only: wait for room instead of dropping (no real time to keep up with).
  bool waitWhenFull = false;
};

struct RecorderStats {
  std::string dir;
  std::uint64_t framesWritten = 0;
  std::uint64_t framesDropped = 0;  // queue full: the writer could not keep up
  std::uint64_t rowsWritten = 0;    // commands.csv + link.jsonl rows
  std::uint64_t rowsDropped = 0;
  double duration_s = 0;            // since the recording started
  std::string error;                // the first write error ("" = none); recording stops writing frames
  bool active = false;
};

class Recorder {
 public:
  // Creates `dir` (and images/), writes camera.yaml, params.json and the CSV
  // headers, starts the writer thread. Refuses a folder that already holds a
  // recording (poses.csv present): a recording is never overwritten.
  static std::unique_ptr<Recorder> open(const std::string& dir, const CameraModel& camera,
                                        const ParamValues& params, const RecorderOptions& opt, std::string& error);
  ~Recorder();  // stop()
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // All thread-safe and non-blocking. Times are monotonicSeconds().
  void addFrame(const FrameResultPtr& r);
  void addCommand(double t_s, const Twist& command, const std::string& source);
  void addOdometry(const Odometry& odo);
  void addLinkStatus(double t_s, const RobotStatus& status);
  void addEvent(double t_s, const std::string& kind, const std::string& message);
  void paramsChanged(double t_s, const ParamValues& params);

  // Writes what is queued, recording.json, and joins the writer. Idempotent.
  RecorderStats stop();
  RecorderStats stats() const;
  const std::string& dir() const;

  struct Impl;

 private:
  explicit Recorder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::session
