#pragma once
// Plays a recording (the Recorder's folder, or `sightline-cli render`'s) as a
// FrameSource: at its recorded rate (poses.csv timestamps) times a speed
// factor, or as fast as the pipeline takes frames (speed 0), never dropping a
// frame — a frame goes out only once the previous one was consumed
// (frameConsumed), so the capture stage's latest-wins slot never replaces one.
// Pause, step, seek, loop; at the end it waits (paused) instead of finishing,
// so that a seek can bring it back.
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sightline/common/frame_source.hpp"
#include "sightline/common/pose_file.hpp"

namespace sightline::session {

// A folder with camera.yaml, images/ and poses.csv.
bool isRecordingFolder(const std::string& dir);

struct Recording {
  std::string dir;
  CameraModel camera;
  std::vector<std::string> images;  // full paths, frame order
  std::vector<TimedPose> poses;     // one per image
  std::string warning;              // e.g. a truncated last line that was left out ("" = none)
  bool hasCamera = true;            // false: a plain image folder (no camera.yaml)
  bool hasPoses = true;             // false: a plain image folder (times are nominal, 10 frames/s)
};

// Reads the folder; a torn last line of poses.csv (a recording killed mid-row)
// and poses without an image are left out with a warning, any other defect is
// an error naming the file and line. images are matched to poses by index.
std::optional<Recording> readRecording(const std::string& dir, std::string& error);
// readRecording's checks on what it read from `dir`: the camera, the text of
// poses.csv and images/ (full paths, frame order); the same result, warning
// and errors (which name `dir` and its poses.csv). readRecording calls it
// after reading the folder; fuzz_recording_index calls it without files.
std::optional<Recording> indexRecording(const std::string& dir, const CameraModel& camera, std::string posesText,
                                        std::vector<std::string> images, std::string& error);

struct ReplayState {
  long long count = 0;
  long long shown = -1;     // index of the frame last handed out (-1 = none yet)
  double t_s = 0;           // its recorded time
  double duration_s = 0;    // recorded time of the last frame
  bool playing = true;
  bool loop = false;
  bool atEnd = false;       // played through (not looping): waits for play / seek
  double speed = 1.0;       // 0 = as fast as the pipeline
  std::uint64_t endCount = 0;  // times the end was reached (for an end notice)
};

class ReplaySource : public FrameSource {
 public:
  static std::unique_ptr<ReplaySource> open(const std::string& dir, std::string& error);
  // A plain folder of images (sorted by name): no camera, no poses; plays as
  // fast as the pipeline takes frames (speed 0), with the same controls.
  static std::unique_ptr<ReplaySource> openImageFolder(const std::string& dir, std::string& error);
  explicit ReplaySource(Recording rec);

  // FrameSource. next() waits at most ~50 ms, returning nullopt with no error
  // while paused, not yet due, or waiting for the previous frame to be consumed.
  std::optional<Frame> next(std::string& error) override;
  bool finished() const override { return false; }
  std::string description() const override;
  bool isLive() const override { return false; }
  long long frameCount() const override { return static_cast<long long>(rec_.images.size()); }
  std::optional<CameraModel> camera() const override {
    return rec_.hasCamera ? std::optional<CameraModel>(rec_.camera) : std::nullopt;
  }

  // Controls (any thread).
  void setPlaying(bool playing);  // play at the end starts again from frame 0
  void step(int delta = 1);       // pauses, then hands out shown + delta
  void seek(long long index);     // hands out frame `index` next (clamped), playing or not
  void refresh();                 // hands out the shown frame again (new parameters on a paused frame)
  void setSpeed(double factor);   // 0 = as fast as the pipeline; otherwise 0.05 .. 20
  void setLoop(bool loop);
  ReplayState state() const;
  // The pipeline consumed the frame with this seq: the next one may go.
  void frameConsumed(std::uint64_t seq);
  // Called (on the caller's thread) when the next frame does not follow the
  // shown one (seek, step back, loop): the session resets the pipeline's history.
  void setOnDiscontinuity(std::function<void()> cb);
  const Recording& recording() const { return rec_; }
  // How long to wait for a consumption before sending the next frame anyway
  // (a frame the pipeline rejected produces no result).
  static constexpr double kConsumeTimeout_s = 0.5;

 private:
  bool dueLocked(double now_s, double& wait_s) const;
  void jumpLocked(long long index);
  Recording rec_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  long long nextIndex_ = 0;
  long long shown_ = -1;
  bool playing_ = true, loop_ = false, atEnd_ = false;
  bool oneShot_ = false;  // deliver nextIndex_ even if paused (seek, step, refresh)
  double speed_ = 1.0;
  double anchorWall_s_ = -1, anchorRec_s_ = 0;  // pacing: recorded time anchorRec_s_ is due at anchorWall_s_
  std::uint64_t seq_ = 0, consumedSeq_ = 0;
  bool inFlight_ = false;
  double sentAt_s_ = 0;
  std::uint64_t endCount_ = 0;
  std::function<void()> onDiscontinuity_;
};

}  // namespace sightline::session
