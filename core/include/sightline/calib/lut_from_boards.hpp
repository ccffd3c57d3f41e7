#pragma once
// Clarke's direct mapping (seed 003 sec. 4.2): a pixel -> floor lookup table
// from views of a chessboard lying on the floor at known places, with no
// camera model. Each board cell (four neighbouring corners, whose floor
// positions are known) maps its image quadrilateral onto its floor square by
// the homography of those four points; every table node inside a cell takes
// the cell's floor point. Nodes no board covers stay invalid, so the table's
// valid area is where boards were laid (Clarke filled the rest by a
// spring-model interpolation and low-pass filtering; we leave it invalid
// rather than extrapolate).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/calib/board.hpp"
#include "sightline/calib/mount.hpp"
#include "sightline/geometry/ground_lut.hpp"

namespace sightline::calib {

struct FloorBoardView {
  std::vector<cv::Point2f> corners;  // as findBoard returns them
  BoardPlacement place;
};

// Which boardCornersOnFloor labelling fits the view without a camera model:
// floor points nearer the robot appear lower in the image, and points to the
// robot's left further left.
int labellingFromImage(const std::vector<cv::Point2f>& corners, const BoardSpec& board, const BoardPlacement& place);

// The table for `image` sized views; nodes covered by several boards take the mean.
GroundLut groundLutFromBoards(const std::vector<FloorBoardView>& views, const BoardSpec& board, cv::Size image,
                              int step_px = 8);

}  // namespace sightline::calib
