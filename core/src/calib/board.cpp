#include "sightline/calib/board.hpp"

#include <algorithm>
#include <cmath>
#include <regex>
#include <sstream>

#include "charuco_internal.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace sightline::calib {

cv::Size BoardSpec::patternSize() const {
  return kind == BoardKind::Charuco ? cv::Size(cols - 1, rows - 1) : cv::Size(cols, rows);
}

std::vector<cv::Point3f> BoardSpec::objectPoints() const {
  const cv::Size n = patternSize();
  std::vector<cv::Point3f> p;
  p.reserve(static_cast<size_t>(n.area()));
  for (int j = 0; j < n.height; ++j)
    for (int i = 0; i < n.width; ++i)
      p.emplace_back(static_cast<float>(i * square_m), static_cast<float>(j * square_m), 0.f);
  return p;
}

std::string BoardSpec::text() const {
  std::ostringstream s;
  s << (kind == BoardKind::Charuco ? "charuco:" : "chessboard:") << cols << 'x' << rows << ':' << square_m;
  if (kind == BoardKind::Charuco) s << ':' << marker_m << ':' << dictionaryName;
  return s.str();
}

std::optional<BoardSpec> parseBoardSpec(const std::string& text, std::string& error, BoardKinds accept) {
  if (text.rfind("charuco:", 0) == 0) {
    if (accept == BoardKinds::Any) return parseCharucoSpec(text, error);
    error = "--board '" + text + "': a ChArUco board is for intrinsics only; this needs chessboard:COLSxROWS:SQUARE_M";
    return std::nullopt;
  }
  static const std::regex re(R"(chessboard:(\d+)[xX](\d+):([0-9]*\.?[0-9]+(?:[eE][-+]?\d+)?))");
  std::smatch m;
  if (!std::regex_match(text, m, re)) {
    if (accept == BoardKinds::Any) {
      error = "--board '" + text +
              "' is neither chessboard:COLSxROWS:SQUARE_M (e.g. chessboard:9x6:0.025) nor "
              "charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT (e.g. charuco:8x6:0.03:0.022:DICT_4X4_50)";
      return std::nullopt;
    }
    error = "--board '" + text + "' is not chessboard:COLSxROWS:SQUARE_M (e.g. chessboard:9x6:0.025)";
    return std::nullopt;
  }
  BoardSpec b;
  b.cols = std::stoi(m[1]);
  b.rows = std::stoi(m[2]);
  b.square_m = std::stod(m[3]);
  if (b.cols < 3 || b.rows < 3 || b.cols > 50 || b.rows > 50) {
    error = "--board '" + text + "': inner corners must be 3..50 in each direction";
    return std::nullopt;
  }
  if (!(b.square_m > 0.001 && b.square_m < 1.0)) {
    error = "--board '" + text + "': the square size is in metres and must be in 0.001..1";
    return std::nullopt;
  }
  return b;
}

namespace {
cv::Mat toGrey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat g;
  cv::cvtColor(image, g, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}
}  // namespace

namespace {
std::optional<std::vector<cv::Point2f>> findClassic(const cv::Mat& grey, const BoardSpec& board) {
  std::vector<cv::Point2f> corners;
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
  if (!cv::findChessboardCorners(grey, board.patternSize(), corners, flags)) return std::nullopt;
  // Half the smallest corner spacing (along rows and columns: a floor board
  // is foreshortened) bounds the window so that it never reaches the next corner.
  double minSpacing = 1e9;
  for (int j = 0; j < board.rows; ++j)
    for (int i = 0; i < board.cols; ++i) {
      const cv::Point2f& p = corners[j * board.cols + i];
      if (i + 1 < board.cols) minSpacing = std::min(minSpacing, cv::norm(corners[j * board.cols + i + 1] - p));
      if (j + 1 < board.rows) minSpacing = std::min(minSpacing, cv::norm(corners[(j + 1) * board.cols + i] - p));
    }
  const int win = std::clamp(static_cast<int>(minSpacing / 2) - 1, 2, 11);
  cv::cornerSubPix(grey, corners, {win, win}, {-1, -1},
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.001));
  return corners;
}

// The sector-based detector finds boards the classic one misses (oblique
// floor views with small far squares) and is sub-pixel accurate itself.
std::optional<std::vector<cv::Point2f>> findSectorBased(const cv::Mat& grey, const BoardSpec& board) {
  std::vector<cv::Point2f> corners;
  // The exhaustive search only when the quick one fails.
  for (const int extra : {0, static_cast<int>(cv::CALIB_CB_EXHAUSTIVE)})
    if (cv::findChessboardCornersSB(grey, board.patternSize(), corners,
                                    cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_ACCURACY | extra))
      return corners;
  return std::nullopt;
}
}  // namespace

std::optional<std::vector<cv::Point2f>> findBoard(const cv::Mat& image, const BoardSpec& board,
                                                  BoardDetector first) {
  if (image.empty()) return std::nullopt;
  if (board.kind == BoardKind::Charuco) {  // whole or not at all, in id order
    const auto d = detectBoard(image, board, first);
    if (!d || !d->complete(board)) return std::nullopt;
    std::vector<cv::Point2f> corners(d->corners.size());
    for (size_t k = 0; k < d->ids.size(); ++k) corners[static_cast<size_t>(d->ids[k])] = d->corners[k];
    return corners;
  }
  const cv::Mat grey = toGrey(image);
  if (first == BoardDetector::SectorBased) {
    if (auto c = findSectorBased(grey, board)) return c;
    return findClassic(grey, board);
  }
  if (auto c = findClassic(grey, board)) return c;
  return findSectorBased(grey, board);
}

double boardEdgeWidth_px(const cv::Mat& image, const BoardSpec& board, const std::vector<cv::Point2f>& corners) {
  const cv::Scalar s = cv::estimateChessboardSharpness(toGrey(image), board.patternSize(), corners);
  return s[0];
}

namespace {
// Angle at b between b->a and b->c.
double angleAt(cv::Point2f a, cv::Point2f b, cv::Point2f c) {
  const cv::Point2f ab = a - b, cb = c - b;
  return std::acos(std::clamp(ab.dot(cb) / (cv::norm(ab) * cv::norm(cb)), -1.0, 1.0));
}
}  // namespace

ViewParams viewParams(const std::vector<cv::Point2f>& corners, const BoardSpec& board, cv::Size image) {
  const cv::Size n = board.patternSize();
  const cv::Point2f ul = corners[0], ur = corners[n.width - 1], dl = corners[(n.height - 1) * n.width],
                    dr = corners.back();
  // Quadrilateral area from its two diagonals' cross product.
  const cv::Point2f p = dr - ul, q = dl - ur;
  const double area = std::abs(p.x * q.y - p.y * q.x) / 2.0;
  const double border = std::sqrt(area);
  double mx = 0, my = 0;
  for (const auto& c : corners) {
    mx += c.x;
    my += c.y;
  }
  mx /= corners.size();
  my /= corners.size();
  ViewParams v;
  v.x = std::clamp((mx - border / 2) / (image.width - border), 0.0, 1.0);
  v.y = std::clamp((my - border / 2) / (image.height - border), 0.0, 1.0);
  v.size = std::sqrt(area / (static_cast<double>(image.width) * image.height));
  v.skew = std::min(1.0, 2.0 * std::abs(M_PI / 2 - angleAt(ul, ur, dr)));
  return v;
}

double viewDistance(const ViewParams& a, const ViewParams& b) {
  return std::abs(a.x - b.x) + std::abs(a.y - b.y) + std::abs(a.size - b.size) + std::abs(a.skew - b.skew);
}

}  // namespace sightline::calib
