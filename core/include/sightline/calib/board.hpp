#pragma once
// A planar calibration target: a chessboard ("chessboard:COLSxROWS:SQUARE_M",
// inner corners as OpenCV counts them) or a ChArUco board
// ("charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT", squares as OpenCV's
// CharucoBoard counts them, ArUco markers in the white squares, so a board
// seen only in part still gives identified corners); detection with sub-pixel refinement,
// a sharpness figure to reject blurred views, and the view parameters
// (x, y, size, skew) that the coverage of a calibration is measured in (the
// four figures ROS camera_calibration shows).
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sightline::calib {

enum class BoardKind { Chessboard, Charuco };

struct BoardSpec {
  int cols = 9;  // chessboard: inner corners along a row; ChArUco: squares along a row
  int rows = 6;  // chessboard: inner corners along a column; ChArUco: squares along a column
  double square_m = 0.025;
  BoardKind kind = BoardKind::Chessboard;
  double marker_m = 0;         // ChArUco: the markers' side
  int dictionary = -1;         // ChArUco: cv::aruco::PREDEFINED_DICTIONARY_NAME
  std::string dictionaryName;  // ChArUco: as written in the spec, e.g. DICT_4X4_50
  // Inner corners: a chessboard's {cols, rows}, a ChArUco board's {cols - 1, rows - 1}.
  cv::Size patternSize() const;
  // Inner corner (i, j) at (i * square, j * square, 0), row-major as OpenCV
  // reports them (a ChArUco corner's id is its index here).
  std::vector<cv::Point3f> objectPoints() const;
  std::string text() const;  // back to the spec string
};

// Which kinds a caller accepts: the mount and the lookup table need a whole
// chessboard; intrinsics take either.
enum class BoardKinds { ChessboardOnly, Any };

// "chessboard:9x6:0.025" or "charuco:8x6:0.03:0.022:DICT_4X4_50" -> spec;
// nullopt and a one-line message naming what is wrong.
std::optional<BoardSpec> parseBoardSpec(const std::string& text, std::string& error,
                                        BoardKinds accept = BoardKinds::ChessboardOnly);

// The board's corners found in one image: `corners[k]` is inner corner
// `ids[k]` (an index into objectPoints()). A chessboard is found whole or not
// at all; a ChArUco board may be partial.
struct BoardDetection {
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  bool complete(const BoardSpec& board) const { return static_cast<int>(ids.size()) == board.patternSize().area(); }
};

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

// Chessboard: findBoard's corners with ids 0..n-1. ChArUco: markers, then the
// corners between them (cv::aruco::interpolateCornersCharuco, sub-pixel);
// nullopt when fewer than `minCharucoCorners` corners, or only collinear ones, are found.
std::optional<BoardDetection> detectBoard(const cv::Mat& image, const BoardSpec& board,
                                          BoardDetector first = BoardDetector::Classic, int minCharucoCorners = 8);

// Every inner corner of the board in the image: the detection itself when it
// is complete, else the plane-to-image homography of the found corners
// extended to the missing ones (lens distortion ignored: for the coverage and
// duplicate figures, not for calibration).
std::vector<cv::Point2f> fullGridCorners(const BoardDetection& d, const BoardSpec& board);

// The board drawn flat (ChArUco: cv::aruco::CharucoBoard::draw; chessboard:
// black and white squares), `px_per_square` pixels a square and a white margin
// of one square. For printing and for tests.
cv::Mat drawBoard(const BoardSpec& board, int px_per_square);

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
