#include "sightline/calib/lut_from_boards.hpp"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace sightline::calib {

int labellingFromImage(const std::vector<cv::Point2f>& corners, const BoardSpec& board, const BoardPlacement& place) {
  int best = 0;
  double bestScore = -std::numeric_limits<double>::infinity();
  for (int l = 0; l < 4; ++l) {
    const auto floor = boardCornersOnFloor(board, place, l);
    // Agreement of image order with floor order: range falls as the row
    // grows, y (left) falls as the column grows. Products of centred values.
    double mv = 0, mu = 0, mr = 0, my = 0;
    const double n = static_cast<double>(corners.size());
    for (size_t i = 0; i < corners.size(); ++i) {
      mu += corners[i].x / n;
      mv += corners[i].y / n;
      mr += std::hypot(floor[i].x, floor[i].y) / n;
      my += floor[i].y / n;
    }
    double score = 0;
    for (size_t i = 0; i < corners.size(); ++i)
      score += -(corners[i].y - mv) * (std::hypot(floor[i].x, floor[i].y) - mr) - (corners[i].x - mu) * (floor[i].y - my);
    if (score > bestScore) {
      bestScore = score;
      best = l;
    }
  }
  return best;
}

GroundLut groundLutFromBoards(const std::vector<FloorBoardView>& views, const BoardSpec& board, cv::Size image,
                              int step_px) {
  GroundLut t;
  t.imageWidth = image.width;
  t.imageHeight = image.height;
  t.step_px = step_px;
  t.nodeCols = GroundLut::nodesFor(image.width, step_px);
  t.nodeRows = GroundLut::nodesFor(image.height, step_px);
  const size_t n = static_cast<size_t>(t.nodeCols) * t.nodeRows;
  std::vector<double> sx(n, 0), sy(n, 0), cnt(n, 0);
  for (const auto& v : views) {
    const auto floor = boardCornersOnFloor(board, v.place, labellingFromImage(v.corners, board, v.place));
    for (int j = 0; j + 1 < board.rows; ++j)
      for (int i = 0; i + 1 < board.cols; ++i) {
        const int k[4] = {j * board.cols + i, j * board.cols + i + 1, (j + 1) * board.cols + i + 1,
                          (j + 1) * board.cols + i};
        std::vector<cv::Point2f> quad, sq;
        for (int q : k) {
          quad.push_back(v.corners[q]);
          sq.emplace_back(floor[q].x, floor[q].y);
        }
        const cv::Matx33d H = cv::getPerspectiveTransform(quad, sq);
        const cv::Rect box = cv::boundingRect(quad);
        for (int nj = std::max(0, box.y / step_px); nj <= (box.y + box.height) / step_px && nj < t.nodeRows; ++nj)
          for (int ni = std::max(0, box.x / step_px); ni <= (box.x + box.width) / step_px && ni < t.nodeCols; ++ni) {
            const cv::Point2f p(static_cast<float>(ni * step_px), static_cast<float>(nj * step_px));
            if (cv::pointPolygonTest(quad, p, false) < 0) continue;
            const cv::Vec3d f = H * cv::Vec3d(p.x, p.y, 1.0);
            const size_t m = static_cast<size_t>(nj) * t.nodeCols + ni;
            sx[m] += f[0] / f[2];
            sy[m] += f[1] / f[2];
            cnt[m] += 1;
          }
      }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  t.x_m.assign(n, nan);
  t.y_m.assign(n, nan);
  t.w.assign(n, nan);
  for (size_t m = 0; m < n; ++m) {
    if (cnt[m] == 0) continue;
    t.x_m[m] = sx[m] / cnt[m];
    t.y_m[m] = sy[m] / cnt[m];
    t.w[m] = 1.0;  // plain bilinear between nodes: no camera model to weight by
  }
  t.source = std::to_string(views.size()) + " floor board view(s)";
  return t;
}

}  // namespace sightline::calib
