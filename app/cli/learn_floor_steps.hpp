#pragma once
// The steps of `sightline-cli learn-floor` (cmd_learn_floor.cpp): reading the
// floor images and building the floor region.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/frame_source.hpp"
#include "sightline/geometry/camera_model.hpp"

namespace sightline::cli::learn_floor {

struct Args {
  std::string input, out, space = "rgb", region = "bottom_band", cameraFile;
  double fraction = 0.5, minModeWeight = 0.05;
  int modes = 1, maxImages = 100;
};

std::string sizeText(const cv::Size& s);
// Every step-th colour frame of a long input, so that at most maxImages are held;
// all of one size. "" or what was wrong; `skipped` counts unreadable/grey inputs.
std::string readImages(FrameSource& src, int maxImages, std::vector<cv::Mat>& images, long long& skipped);
// The floor region: the colour detector's own safe region shapes, limited to
// the pixels that see the floor when a camera is given. Empty = all pixels.
std::string floorRegion(const Args& a, const cv::Size& size, const std::optional<CameraModel>& camera,
                        cv::Mat1b& region);

}  // namespace sightline::cli::learn_floor
