// Recording index (a recording folder as the Recorder writes it: camera.yaml,
// images/, poses.csv): session::indexRecording, the part of readRecording that
// checks poses.csv against images/ once the folder has been read. The first
// input byte picks how many images the folder lists (0..4), the rest is the
// text of poses.csv; the camera is a valid one (its reader has its own target).
// Whatever the index, the result is a recording or an error naming the
// recording or the poses file. An accepted one pairs every image with one
// pose, keeps the poses finite and consecutively numbered, and warns exactly
// when the last line was cut off.
// Until Dec 24 readRecording was the only entry point: every input was written
// to a folder in /dev/shm and camera.yaml parsed again each time (~650 inputs/s).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "sightline/geometry/camera_model.hpp"
#include "sightline/session/replay_source.hpp"

namespace {
const char* const kDir = "fuzz-recording";
std::vector<std::string> imagePaths(int count) {
  std::vector<std::string> paths;
  for (int i = 0; i < count; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "%s/images/%06d.png", kDir, i);
    paths.emplace_back(name);
  }
  return paths;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const sightline::CameraModel camera = sightline::CameraModel::withFov(64, 48, 60);
  const int images = data[0] % 5;
  const std::string poses(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string error;
  const auto rec = sightline::session::indexRecording(kDir, camera, poses, imagePaths(images), error);
  if (!rec) {
    if (error.find("recording '") == std::string::npos && error.find("poses file '") == std::string::npos)
      std::abort();  // the message must name what it read
    return 0;
  }
  if (rec->images.empty() || rec->images.size() != static_cast<std::size_t>(images)) std::abort();
  if (rec->poses.size() != rec->images.size()) std::abort();
  for (std::size_t i = 0; i < rec->poses.size(); ++i) {
    const auto& p = rec->poses[i];
    if (!std::isfinite(p.t_s) || !std::isfinite(p.pose.x_m) || !std::isfinite(p.pose.y_m) ||
        !std::isfinite(p.pose.theta_rad))
      std::abort();
    if (i > 0 && p.frame != rec->poses[i - 1].frame + 1) std::abort();
  }
  const bool cutOff = !poses.empty() && poses.back() != '\n';
  if (cutOff != !rec->warning.empty()) std::abort();
  return 0;
}
