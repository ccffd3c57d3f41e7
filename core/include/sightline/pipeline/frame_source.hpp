#pragma once
// The file and camera frame sources: image folder (sorted by file name), video
// file, V4L2 camera. The FrameSource interface itself is in common; the
// simulator's source is in sim (sim/sim_frame_source.hpp) so that the pipeline
// module never depends on the simulator. A spec naming the simulator
// ("sim:NAME") is resolved above pipeline, by the session builder.
#include <memory>
#include <string>
#include <vector>

#include "sightline/common/frame_source.hpp"

namespace sightline {

// Image files (png, jpg, jpeg, bmp, ppm, pgm, tif, tiff) of a folder, sorted by name.
std::unique_ptr<FrameSource> openImageFolder(const std::string& dir, std::string& error);
std::unique_ptr<FrameSource> openVideoFile(const std::string& path, std::string& error);
// "0", "1" ... or "/dev/videoN".
std::unique_ptr<FrameSource> openCamera(const std::string& indexOrDevice, std::string& error);

// A network camera by URL (http://, https://, rtsp://, rtsps://: HTTP MJPEG,
// RTSP) through OpenCV's FFmpeg backend (network_source.cpp). The first
// connection must succeed (else nullptr and `error`); afterwards a stream that
// dies is reconnected with back-off, and next() says so in `error`.
struct NetworkStreamOptions {
  int openTimeout_ms = 4000, readTimeout_ms = 3000;
  double firstRetry_s = 0.25, maxRetry_s = 4.0;  // back-off doubles from the first to the max
};
bool isNetworkUrl(const std::string& spec);
std::unique_ptr<FrameSource> openNetworkStream(const std::string& url, std::string& error,
                                               const NetworkStreamOptions& opt = {});

// "camera:N", "/dev/videoN", a network URL, a folder, or a video file. "sim:NAME" is refused
// here with a message pointing at the session (session::openSourceSpec).
std::unique_ptr<FrameSource> openFrameSource(const std::string& spec, std::string& error);

std::vector<std::string> listImageFiles(const std::string& dir);

}  // namespace sightline
