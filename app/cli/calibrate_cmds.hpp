#pragma once
// `sightline-cli calibrate <what>`: the subcommands (cmd_calibrate*.cpp) and
// the input reading they share.
#include <functional>
#include <string>

#include <opencv2/core.hpp>

namespace sightline::cli {

int calibrateIntrinsics(int argc, char** argv);
int calibrateMount(int argc, char** argv);
int calibrateLut(int argc, char** argv);

// Every image of `input` — one image file, a folder (sorted by name) or a
// video — to `onImage(name, image)`; an unreadable one arrives as an empty
// image. Returns "" or why the input could not be opened at all.
std::string forEachInputImage(const std::string& input,
                              const std::function<void(const std::string&, const cv::Mat&)>& onImage);

}  // namespace sightline::cli
