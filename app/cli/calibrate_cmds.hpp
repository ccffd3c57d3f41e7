#pragma once
// `sightline-cli calibrate <what>`: the subcommands (cmd_calibrate*.cpp) and
// the input reading they share.
#include <functional>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "sightline/common/frame_source.hpp"

namespace sightline::cli {

int calibrateIntrinsics(int argc, char** argv);
int calibrateMount(int argc, char** argv);
int calibrateLut(int argc, char** argv);

// `input` as a source (cmd_calibrate_input.cpp): one image file, a folder
// (sorted by name), a video, or a live camera (camera:N, /dev/videoN);
// nullptr and a one-line message when it cannot be opened.
std::unique_ptr<FrameSource> openCalibrationInput(const std::string& input, std::string& error);

// Every image of `input` — one image file, a folder (sorted by name) or a
// video — to `onImage(name, image)`; an unreadable one arrives as an empty
// image. Returns "" or why the input could not be opened at all (a live
// camera is refused: the mount and the lookup table read files).
std::string forEachInputImage(const std::string& input,
                              const std::function<void(const std::string&, const cv::Mat&)>& onImage);

}  // namespace sightline::cli
