// Recording index (a recording folder as the Recorder writes it: camera.yaml,
// images/, poses.csv), read by session::readRecording. The first input byte
// picks how many image files the folder holds (0..4), the rest is poses.csv;
// camera.yaml is a valid camera (its reader has its own target). Whatever the
// index, the reader returns a recording or an error naming the recording or
// the poses file. An accepted one pairs every image with one pose, keeps the
// poses finite and consecutively numbered, and warns exactly when the last line
// was cut off.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "sightline/geometry/camera_model.hpp"
#include "sightline/session/replay_source.hpp"

namespace fs = std::filesystem;

namespace {
// One folder per process, in memory when /dev/shm exists.
const fs::path& folder() {
  static const fs::path dir = [] {
    const fs::path base = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    fs::path d = base / ("sightline-fuzz-recording-" + std::to_string(::getpid()));
    fs::create_directories(d / "images");
    std::ofstream(d / "camera.yaml") << sightline::cameraToYaml(sightline::CameraModel::withFov(64, 48, 60));
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(folder(), ec);
    });
    return d;
  }();
  return dir;
}
// Makes images/ hold exactly `count` files. The folder is the harness's own, so
// the count on disk is remembered and nothing is touched while it stays the same
// (checking or removing four files on every input: ~7% of its CPU time).
void setImages(int count) {
  static int onDisk = -1;  // unknown at first: check every file once
  if (count == onDisk) return;
  for (int i = 0; i < 4; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    const fs::path p = folder() / "images" / name;
    std::error_code ec;
    if (i < count && !fs::exists(p, ec))
      std::ofstream(p) << "";  // listed by name; the reader does not decode images
    else if (i >= count)
      fs::remove(p, ec);
  }
  onDisk = count;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int images = data[0] % 5;
  const std::string poses(reinterpret_cast<const char*>(data + 1), size - 1);
  setImages(images);
  static const std::string dir = folder().string(), posesPath = (folder() / "poses.csv").string();
  std::ofstream(posesPath, std::ios::binary | std::ios::trunc) << poses;
  std::string error;
  const auto rec = sightline::session::readRecording(dir, error);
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
