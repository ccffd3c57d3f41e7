#include "sightline/session/replay_source.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "sightline/pipeline/frame_source.hpp"

namespace sightline::session {
namespace fs = std::filesystem;

bool isRecordingFolder(const std::string& dir) {
  std::error_code ec;
  const fs::path d(dir);
  return fs::is_directory(d, ec) && fs::is_regular_file(d / "camera.yaml", ec) && fs::is_directory(d / "images", ec) &&
         fs::is_regular_file(d / "poses.csv", ec);
}

std::optional<Recording> readRecording(const std::string& dir, std::string& error) {
  if (!isRecordingFolder(dir)) {
    error = "'" + dir + "' is not a recording (it needs camera.yaml, images/ and poses.csv)";
    return std::nullopt;
  }
  const fs::path d(dir);
  const CameraFileResult cf = readCameraFile((d / "camera.yaml").string());
  if (!cf.camera) {
    error = "recording '" + dir + "': camera.yaml: " + cf.error;
    return std::nullopt;
  }
  std::ifstream in(d / "poses.csv", std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return indexRecording(dir, *cf.camera, ss.str(), listImageFiles((d / "images").string()), error);
}

std::optional<Recording> indexRecording(const std::string& dir, const CameraModel& camera, std::string posesText,
                                        std::vector<std::string> images, std::string& error) {
  Recording rec;
  rec.dir = dir;
  rec.camera = camera;
  // A recording killed while writing a row leaves a last line with no newline.
  if (!posesText.empty() && posesText.back() != '\n') {
    const auto cut = posesText.find_last_of('\n');
    posesText.erase(cut == std::string::npos ? 0 : cut + 1);
    rec.warning = "poses.csv: the last line is incomplete (the recording was cut off) and is left out";
  }
  const std::string posesPath = (fs::path(dir) / "poses.csv").string();
  if (std::string e = parsePoseFile(posesText, "poses file '" + posesPath + "'", rec.poses); !e.empty()) {
    error = e;
    return std::nullopt;
  }
  rec.images = std::move(images);
  if (rec.images.empty()) {
    error = "recording '" + dir + "': images/ holds no image";
    return std::nullopt;
  }
  if (rec.images.size() > rec.poses.size()) {
    error = "recording '" + dir + "': " + std::to_string(rec.images.size()) + " images but only " +
            std::to_string(rec.poses.size()) + " poses in poses.csv";
    return std::nullopt;
  }
  if (rec.poses.size() > rec.images.size()) rec.poses.resize(rec.images.size());  // the last pose's image never landed
  return rec;
}

std::unique_ptr<ReplaySource> ReplaySource::open(const std::string& dir, std::string& error) {
  auto rec = readRecording(dir, error);
  if (!rec) return nullptr;
  return std::make_unique<ReplaySource>(std::move(*rec));
}

std::unique_ptr<ReplaySource> ReplaySource::openImageFolder(const std::string& dir, std::string& error) {
  Recording rec;
  rec.dir = dir;
  rec.hasCamera = rec.hasPoses = false;
  rec.images = listImageFiles(dir);
  if (rec.images.empty()) {
    error = "no image files (png, jpg, bmp, ppm, pgm, tif) in folder '" + dir + "'";
    return nullptr;
  }
  for (std::size_t i = 0; i < rec.images.size(); ++i)
    rec.poses.push_back(TimedPose{static_cast<long long>(i), 0.1 * static_cast<double>(i), {}});
  auto src = std::make_unique<ReplaySource>(std::move(rec));
  src->setSpeed(0);
  return src;
}

ReplaySource::ReplaySource(Recording rec) : rec_(std::move(rec)) {}

std::string ReplaySource::description() const {
  return (rec_.hasPoses ? "recording " : "image folder ") + rec_.dir + " (" + std::to_string(rec_.images.size()) +
         " frames)";
}

// Under m_. Whether frame nextIndex_ may go now; otherwise how long to wait.
bool ReplaySource::dueLocked(double now_s, double& wait_s) const {
  wait_s = 0.05;
  if (oneShot_) return true;
  if (!playing_ || atEnd_) return false;
  if (speed_ <= 0 || anchorWall_s_ < 0) return true;
  const double due = anchorWall_s_ + (rec_.poses[nextIndex_].t_s - anchorRec_s_) / speed_;
  if (now_s >= due) return true;
  wait_s = due - now_s;
  return false;
}

void ReplaySource::jumpLocked(long long index) {
  nextIndex_ = std::clamp<long long>(index, 0, frameCount() - 1);
  atEnd_ = false;
  anchorWall_s_ = -1;
}

std::optional<Frame> ReplaySource::next(std::string& error) {
  const long long n = frameCount();
  bool discontinuity = false;
  long long idx = 0;
  {
    std::unique_lock lk(m_);
    const double deadline = monotonicSeconds() + 0.05;
    for (;;) {
      const double now = monotonicSeconds();
      if (!oneShot_ && playing_ && !atEnd_ && nextIndex_ >= n) {
        if (loop_) {
          jumpLocked(0);
          discontinuity = true;
        } else {
          atEnd_ = true;
          playing_ = false;
          ++endCount_;
        }
      }
      const bool gateOpen = !inFlight_ || consumedSeq_ >= seq_ || now - sentAt_s_ > kConsumeTimeout_s;
      double wait_s = 0.05;
      if (gateOpen && dueLocked(now, wait_s)) break;
      if (now >= deadline) {
        lk.unlock();
        if (discontinuity && onDiscontinuity_) onDiscontinuity_();
        return std::nullopt;  // not finished: the capture loop asks again
      }
      cv_.wait_for(lk, std::chrono::duration<double>(std::min(wait_s, deadline - now)));
    }
    idx = nextIndex_;
    const double now = monotonicSeconds();
    if (!oneShot_ && speed_ > 0 && anchorWall_s_ >= 0) {
      // Keep the recorded schedule while less than 0.1 s late; re-anchor when
      // the pipeline held us back longer (no burst to catch up).
      const double due = anchorWall_s_ + (rec_.poses[idx].t_s - anchorRec_s_) / speed_;
      anchorWall_s_ = now - due > 0.1 ? now : due;
    } else {
      anchorWall_s_ = now;
    }
    anchorRec_s_ = rec_.poses[idx].t_s;
    oneShot_ = false;
    shown_ = idx;
    nextIndex_ = idx + 1;
  }
  if (discontinuity && onDiscontinuity_) onDiscontinuity_();
  Frame f;
  f.image = cv::imread(rec_.images[idx], cv::IMREAD_COLOR);
  if (f.image.empty()) {
    error = "recording '" + rec_.dir + "': cannot read image '" + rec_.images[idx] + "'";
    return std::nullopt;
  }
  f.t_s = monotonicSeconds();  // one clock for every source (the recorded time is in state())
  if (rec_.hasPoses) f.odomPose = rec_.poses[idx].pose;  // else the link's odometry, if any
  f.name = fs::path(rec_.images[idx]).stem().string();
  std::lock_guard lk(m_);
  f.seq = ++seq_;
  inFlight_ = true;
  sentAt_s_ = f.t_s;
  return f;
}

void ReplaySource::setPlaying(bool playing) {
  bool discontinuity = false;
  {
    std::lock_guard lk(m_);
    if (playing && atEnd_) {
      jumpLocked(0);
      discontinuity = true;
    }
    playing_ = playing;
    anchorWall_s_ = -1;
  }
  cv_.notify_all();
  if (discontinuity && onDiscontinuity_) onDiscontinuity_();
}

void ReplaySource::step(int delta) {
  long long target;
  {
    std::lock_guard lk(m_);
    // Steps pile up: a second click before the first frame went out counts from that frame.
    const long long base = oneShot_ ? nextIndex_ : shown_;
    target = base < 0 ? 0 : base + delta;
    playing_ = false;
  }
  seek(target);
}

void ReplaySource::seek(long long index) {
  bool discontinuity;
  {
    std::lock_guard lk(m_);
    if (frameCount() == 0) return;
    const long long before = shown_;  // the last frame handed out, not a pending one
    jumpLocked(index);
    discontinuity = nextIndex_ != before + 1;
    oneShot_ = true;
  }
  cv_.notify_all();
  if (discontinuity && onDiscontinuity_) onDiscontinuity_();
}

void ReplaySource::refresh() {
  {
    std::lock_guard lk(m_);
    if (shown_ < 0 || (playing_ && !atEnd_)) return;  // playing: the next frame shows the new parameters anyway
    nextIndex_ = shown_;
    oneShot_ = true;
  }
  cv_.notify_all();
}

void ReplaySource::setSpeed(double factor) {
  {
    std::lock_guard lk(m_);
    speed_ = factor <= 0 ? 0.0 : std::clamp(factor, 0.05, 20.0);
    anchorWall_s_ = -1;
  }
  cv_.notify_all();
}

void ReplaySource::setLoop(bool loop) {
  std::lock_guard lk(m_);
  loop_ = loop;
}

ReplayState ReplaySource::state() const {
  std::lock_guard lk(m_);
  ReplayState s;
  s.count = frameCount();
  s.shown = shown_;
  s.t_s = shown_ >= 0 ? rec_.poses[shown_].t_s - rec_.poses.front().t_s : 0;
  s.duration_s = rec_.poses.empty() ? 0 : rec_.poses.back().t_s - rec_.poses.front().t_s;
  s.playing = playing_;
  s.loop = loop_;
  s.atEnd = atEnd_;
  s.speed = speed_;
  s.endCount = endCount_;
  return s;
}

void ReplaySource::frameConsumed(std::uint64_t seq) {
  {
    std::lock_guard lk(m_);
    consumedSeq_ = std::max(consumedSeq_, seq);
  }
  cv_.notify_all();
}

void ReplaySource::setOnDiscontinuity(std::function<void()> cb) {
  std::lock_guard lk(m_);
  onDiscontinuity_ = std::move(cb);
}

}  // namespace sightline::session
