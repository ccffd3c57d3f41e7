#pragma once
// Measured four-spot positions on file: the spots of Li et al.'s laser rig
// (seed 001) found once on a flat floor — by `sightline-cli four-spot
// --write-spots`, or clicked by hand on a real camera's image — for
// `ground.model = four_spot` (`process --four-spot FILE`) and `four-spot --spots FILE`.
//
// Format (JSON, docs/calibration.md):
//   {"format": "sightline-four-spot", "version": 1,
//    "image_width": 640, "image_height": 480,     // the image the spots were found in
//    "spacing_m": 0.20,                           // 2 D_s: left pair to right pair
//    "rig_y_m": 0.0,                              // optional: the lines' centre, robot y (left +)
//    "spots_px": [[u, v], [u, v], [u, v], [u, v]]}  // Ls1 left near, Ls2 left far, Ls3 right near, Ls4 right far
// Pixels as seen (with the lens's distortion), origin at the top-left pixel's centre.
#include <optional>
#include <string>

#include "sightline/geometry/four_spot_ground.hpp"

namespace sightline {

// nullopt and a one-line message naming the field that is wrong.
std::optional<FourSpotCalibration> parseFourSpotCalibration(const std::string& text, std::string& error);
// The message starts with the file's name.
std::optional<FourSpotCalibration> readFourSpotCalibration(const std::string& path, std::string& error);
std::string fourSpotCalibrationToJson(const FourSpotCalibration& cal);
// Atomic write; "" or the message.
std::string writeFourSpotCalibration(const std::string& path, const FourSpotCalibration& cal);

}  // namespace sightline
