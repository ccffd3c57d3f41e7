#pragma once
// ChArUco specifics of board.cpp (charuco.cpp): the spec's parsing.
#include <optional>
#include <string>

#include "sightline/calib/board.hpp"

namespace sightline::calib {

// "charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT" -> spec; nullopt and a one-line message.
std::optional<BoardSpec> parseCharucoSpec(const std::string& text, std::string& error);

}  // namespace sightline::calib
