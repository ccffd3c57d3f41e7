#pragma once
// The FrameSource interface: anything that yields camera frames (image folder,
// video file, V4L2 camera, the simulator, a recording). It lives in common so
// that sources may be implemented in any module — the simulator's source is in
// sim, the file and camera sources in pipeline — without pipeline knowing sim.
#include <optional>
#include <string>

#include "sightline/common/types.hpp"
#include "sightline/geometry/camera_model.hpp"

namespace sightline {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Blocks until the next frame. nullopt with `error` set when an input could
  // not be read; if finished() is then still false the source goes on (an
  // unreadable file of a folder is skipped) and the caller may call next()
  // again, otherwise the source has ended. Timestamps are steady-clock seconds
  // (monotonicSeconds) for live sources; seq counts frames produced.
  virtual std::optional<Frame> next(std::string& error) = 0;
  // True once the source can give no more frames (end of a folder or video, a
  // camera that failed).
  virtual bool finished() const = 0;
  virtual std::string description() const = 0;
  virtual bool isLive() const = 0;  // camera / simulator (pace themselves) vs files
  // Number of frames if known (folder, video), else -1.
  virtual long long frameCount() const { return -1; }
  // The source's own camera model if it has one (the simulator).
  virtual std::optional<CameraModel> camera() const { return std::nullopt; }
};

}  // namespace sightline
