#pragma once
// A planar chessboard target: its specification ("chessboard:COLSxROWS:SQUARE_M",
// inner corners as OpenCV counts them), detection with sub-pixel refinement,
// a sharpness figure to reject blurred views, and the view parameters
// (x, y, size, skew) that the coverage of a calibration is measured in (the
// four figures ROS camera_calibration shows).
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sightline::calib {

struct BoardSpec {
  int cols = 9;  // inner corners along a row
  int rows = 6;  // inner corners along a column
  double square_m = 0.025;
  cv::Size patternSize() const { return {cols, rows}; }
  // Corner (i, j) at (i * square, j * square, 0), row-major as OpenCV reports them.
  std::vector<cv::Point3f> objectPoints() const;
};

// "chessboard:9x6:0.025" -> spec; nullopt and a message naming what is wrong.
std::optional<BoardSpec> parseBoardSpec(const std::string& text, std::string& error);

// Which OpenCV detector is tried first (the other if it fails): the classic
// findChessboardCorners + cornerSubPix (fast on frontal views, what OpenCV's
// published sample calibration used) or the sector-based
// findChessboardCornersSB (more robust and accurate on oblique floor views,
// about a second per 640x480 image; the classic one can take as long when it fails).
enum class BoardDetector { Classic, SectorBased };

// Corners of the board in an image (grey or BGR), sub-pixel; nullopt when the
// board is not found whole.
std::optional<std::vector<cv::Point2f>> findBoard(const cv::Mat& image, const BoardSpec& board,
                                                  BoardDetector first = BoardDetector::Classic);

// Mean width of the board's black/white edges in pixels (10 %..90 % rise,
// cv::estimateChessboardSharpness): about 1-2 px for a sharp view, larger when
// blurred.
double boardEdgeWidth_px(const cv::Mat& image, const BoardSpec& board, const std::vector<cv::Point2f>& corners);

// Where and how the board appears, each in 0..1 (ROS camera_calibration's
// measures): x, y = the board's centre across the image (shrunk by half the
// board so that a board touching an edge reads 0 or 1), size = sqrt(board area
// / image area), skew = how far the board's corner angle is from 90 degrees
// (2 * |pi/2 - angle|, capped at 1).
struct ViewParams {
  double x = 0, y = 0, size = 0, skew = 0;
};
ViewParams viewParams(const std::vector<cv::Point2f>& corners, const BoardSpec& board, cv::Size image);
// Sum of the absolute differences of the four figures.
double viewDistance(const ViewParams& a, const ViewParams& b);

}  // namespace sightline::calib
