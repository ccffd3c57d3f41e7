#pragma once
// Frame sources behind one interface: image folder (sorted by file name),
// video file, V4L2 camera (index or device path), the simulator.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sightline/common/types.hpp"
#include "sightline/geometry/camera_model.hpp"

namespace sightline {
namespace sim {
class Simulation;
}

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Blocks until the next frame. nullopt with `error` set when an input could
  // not be read; if finished() is then still false the source goes on (an
  // unreadable file of a folder is skipped) and the caller may call next()
  // again, otherwise the source has ended. Timestamps are steady-clock seconds
  // (monotonicSeconds); seq counts frames produced.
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

// Image files (png, jpg, jpeg, bmp, ppm, pgm, tif, tiff) of a folder, sorted by name.
std::unique_ptr<FrameSource> openImageFolder(const std::string& dir, std::string& error);
std::unique_ptr<FrameSource> openVideoFile(const std::string& path, std::string& error);
// "0", "1" ... or "/dev/videoN".
std::unique_ptr<FrameSource> openCamera(const std::string& indexOrDevice, std::string& error);
// Renders the simulation at `fps`, paced in real time. If `stepPhysics`, the
// source also advances the simulation by the elapsed time (when nothing else does).
std::unique_ptr<FrameSource> openSimulator(std::shared_ptr<sim::Simulation> sim, double fps, bool stepPhysics);

// "sim:NAME", "camera:N", "/dev/videoN", a folder, or a video file.
std::unique_ptr<FrameSource> openFrameSource(const std::string& spec, std::string& error);

std::vector<std::string> listImageFiles(const std::string& dir);

}  // namespace sightline
