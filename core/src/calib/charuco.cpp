// ChArUco boards (OpenCV 4.6's contrib aruco module): the spec, detection of
// the markers and the chessboard corners between them, the full grid from a
// partial view, and drawing a board (for printing and for tests).
#include <algorithm>
#include <array>
#include <cctype>
#include <regex>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "charuco_internal.hpp"

namespace sightline::calib {

namespace {

struct NamedDictionary {
  const char* name;
  cv::aruco::PREDEFINED_DICTIONARY_NAME id;
};
constexpr std::array<NamedDictionary, 21> kDictionaries{{
    {"4X4_50", cv::aruco::DICT_4X4_50},
    {"4X4_100", cv::aruco::DICT_4X4_100},
    {"4X4_250", cv::aruco::DICT_4X4_250},
    {"4X4_1000", cv::aruco::DICT_4X4_1000},
    {"5X5_50", cv::aruco::DICT_5X5_50},
    {"5X5_100", cv::aruco::DICT_5X5_100},
    {"5X5_250", cv::aruco::DICT_5X5_250},
    {"5X5_1000", cv::aruco::DICT_5X5_1000},
    {"6X6_50", cv::aruco::DICT_6X6_50},
    {"6X6_100", cv::aruco::DICT_6X6_100},
    {"6X6_250", cv::aruco::DICT_6X6_250},
    {"6X6_1000", cv::aruco::DICT_6X6_1000},
    {"7X7_50", cv::aruco::DICT_7X7_50},
    {"7X7_100", cv::aruco::DICT_7X7_100},
    {"7X7_250", cv::aruco::DICT_7X7_250},
    {"7X7_1000", cv::aruco::DICT_7X7_1000},
    {"ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
    {"APRILTAG_16H5", cv::aruco::DICT_APRILTAG_16h5},
    {"APRILTAG_25H9", cv::aruco::DICT_APRILTAG_25h9},
    {"APRILTAG_36H10", cv::aruco::DICT_APRILTAG_36h10},
    {"APRILTAG_36H11", cv::aruco::DICT_APRILTAG_36h11},
}};

// "DICT_4X4_50", "4x4_50", "dict_apriltag_36h11": case and the DICT_ prefix do not matter.
int dictionaryId(std::string name) {
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::toupper(c); });
  if (name.rfind("DICT_", 0) == 0) name = name.substr(5);
  for (const auto& d : kDictionaries)
    if (name == d.name) return d.id;
  return -1;
}

cv::Ptr<cv::aruco::CharucoBoard> makeCharuco(const BoardSpec& b) {
  return cv::aruco::CharucoBoard::create(b.cols, b.rows, static_cast<float>(b.square_m),
                                         static_cast<float>(b.marker_m),
                                         cv::aruco::getPredefinedDictionary(b.dictionary));
}

cv::Mat toGrey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat g;
  cv::cvtColor(image, g, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

std::optional<BoardDetection> detectCharuco(const cv::Mat& image, const BoardSpec& spec, int minCorners) {
  const cv::Ptr<cv::aruco::CharucoBoard> board = makeCharuco(spec);
  const cv::Mat grey = toGrey(image);
  std::vector<std::vector<cv::Point2f>> markers;
  std::vector<int> markerIds;
  cv::aruco::detectMarkers(grey, board->dictionary, markers, markerIds);
  if (markerIds.empty()) return std::nullopt;
  BoardDetection d;
  cv::aruco::interpolateCornersCharuco(markers, markerIds, grey, board, d.corners, d.ids);
  if (static_cast<int>(d.ids.size()) < std::max(4, minCorners)) return std::nullopt;
  // Corners along one line fix no homography (and add little to a calibration).
  if (cv::aruco::testCharucoCornersCollinear(board, d.ids)) return std::nullopt;
  return d;
}

}  // namespace

std::optional<BoardSpec> parseCharucoSpec(const std::string& text, std::string& error) {
  static const std::regex re(
      R"(charuco:(\d+)[xX](\d+):([0-9]*\.?[0-9]+(?:[eE][-+]?\d+)?):([0-9]*\.?[0-9]+(?:[eE][-+]?\d+)?):([A-Za-z0-9_]+))");
  std::smatch m;
  const std::string head = "--board '" + text + "': ";
  if (!std::regex_match(text, m, re)) {
    error = "--board '" + text +
            "' is not charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT (squares, sides in metres, e.g. "
            "charuco:8x6:0.03:0.022:DICT_4X4_50)";
    return std::nullopt;
  }
  BoardSpec b;
  b.kind = BoardKind::Charuco;
  b.cols = std::stoi(m[1]);
  b.rows = std::stoi(m[2]);
  b.square_m = std::stod(m[3]);
  b.marker_m = std::stod(m[4]);
  b.dictionaryName = m[5];
  b.dictionary = dictionaryId(b.dictionaryName);
  if (b.cols < 3 || b.rows < 3 || b.cols > 50 || b.rows > 50) {
    error = head + "a ChArUco board needs 3..50 squares in each direction";
  } else if (!(b.square_m > 0.001 && b.square_m < 1.0)) {
    error = head + "the square size is in metres and must be in 0.001..1";
  } else if (!(b.marker_m > 0)) {
    error = head + "the marker size must be greater than zero";
  } else if (!(b.marker_m < b.square_m)) {
    error = head + "the marker (" + m[4].str() + " m) must be smaller than the square (" + m[3].str() + " m)";
  } else if (b.dictionary < 0) {
    error = head + "unknown ArUco dictionary '" + b.dictionaryName +
            "' (DICT_4X4_50 .. DICT_7X7_1000, DICT_ARUCO_ORIGINAL, DICT_APRILTAG_16h5 .. DICT_APRILTAG_36h11)";
  } else if (const int need = b.cols * b.rows / 2,
             have = cv::aruco::getPredefinedDictionary(b.dictionary)->bytesList.rows;
             need > have) {
    error = head + "the board needs " + std::to_string(need) + " markers but " + b.dictionaryName + " has only " +
            std::to_string(have);
  } else {
    return b;
  }
  return std::nullopt;
}

std::optional<BoardDetection> detectBoard(const cv::Mat& image, const BoardSpec& board, BoardDetector first,
                                          int minCharucoCorners) {
  if (image.empty()) return std::nullopt;
  if (board.kind == BoardKind::Charuco) return detectCharuco(image, board, minCharucoCorners);
  auto corners = findBoard(image, board, first);
  if (!corners) return std::nullopt;
  BoardDetection d;
  d.corners = std::move(*corners);
  d.ids.resize(d.corners.size());
  for (size_t k = 0; k < d.ids.size(); ++k) d.ids[k] = static_cast<int>(k);
  return d;
}

std::vector<cv::Point2f> fullGridCorners(const BoardDetection& d, const BoardSpec& board) {
  const std::vector<cv::Point3f> obj = board.objectPoints();
  std::vector<cv::Point2f> all(obj.size());
  if (d.complete(board)) {
    for (size_t k = 0; k < d.ids.size(); ++k) all[static_cast<size_t>(d.ids[k])] = d.corners[k];
    return all;
  }
  std::vector<cv::Point2f> found, plane(obj.size());
  for (size_t i = 0; i < obj.size(); ++i) plane[i] = {obj[i].x, obj[i].y};
  for (const int id : d.ids) found.push_back(plane[static_cast<size_t>(id)]);
  const cv::Mat H = cv::findHomography(found, d.corners, 0);
  if (H.empty()) return {};
  cv::perspectiveTransform(plane, all, H);
  return all;
}

cv::Mat drawBoard(const BoardSpec& board, int px_per_square) {
  const int s = std::max(4, px_per_square);
  const cv::Size size((board.kind == BoardKind::Charuco ? board.cols : board.cols + 1) * s + 2 * s,
                      (board.kind == BoardKind::Charuco ? board.rows : board.rows + 1) * s + 2 * s);
  cv::Mat img;
  if (board.kind == BoardKind::Charuco) {
    makeCharuco(board)->draw(size, img, s, 1);
    return img;
  }
  img = cv::Mat(size, CV_8UC1, cv::Scalar(255));
  for (int j = 0; j <= board.rows; ++j)
    for (int i = 0; i <= board.cols; ++i)
      if ((i + j) % 2 == 0) img(cv::Rect(s + i * s, s + j * s, s, s)).setTo(0);
  return img;
}

}  // namespace sightline::calib
