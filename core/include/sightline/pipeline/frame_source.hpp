#pragma once
// Frame sources of the live pipeline: image folder (sorted by file name),
// video file, V4L2 camera (index or device path). The interface itself is in
// common/frame_source.hpp (this header forwards it); the simulator's source is
// sim/sim_frame_source.hpp (the pipeline does not depend on the simulator).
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

// "camera:N", "/dev/videoN", a folder, or a video file. "sim:NAME" is refused
// with a message pointing to sim::openSimulatorSpec (the simulator's own module).
std::unique_ptr<FrameSource> openFrameSource(const std::string& spec, std::string& error);

std::vector<std::string> listImageFiles(const std::string& dir);

}  // namespace sightline
