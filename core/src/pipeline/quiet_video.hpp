#pragma once
// Keeps the video libraries' own log lines (FFmpeg's "moov atom not found",
// OpenCV's GStreamer warnings) off the terminal while a source is opened or
// reconnected: the source reports one clear message of its own instead.
// OPENCV_FFMPEG_LOGLEVEL / OPENCV_LOG_LEVEL set by the user win (for debugging).
#include <cstdlib>

#include <opencv2/core/utils/logger.hpp>

namespace sightline::detail {

class QuietVideoLibraries {
 public:
  QuietVideoLibraries() {
    setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET; read when FFmpeg is first used
    if (!std::getenv("OPENCV_LOG_LEVEL")) {
      previous_ = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
      restore_ = true;
    }
  }
  ~QuietVideoLibraries() {
    if (restore_) cv::utils::logging::setLogLevel(previous_);
  }
  QuietVideoLibraries(const QuietVideoLibraries&) = delete;
  QuietVideoLibraries& operator=(const QuietVideoLibraries&) = delete;

 private:
  cv::utils::logging::LogLevel previous_ = cv::utils::logging::LOG_LEVEL_INFO;
  bool restore_ = false;
};

}  // namespace sightline::detail
