// Figures and tables of the evaluation report.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "report_steps.hpp"
#include "sightline/eval/report.hpp"

namespace sightline {
namespace {
std::string num(double v, const char* f) { return report_detail::fmt(f, v); }
}  // namespace

double obstacleIoU(const EvalCounts& c) {
  // Obstacle union = true obstacles + floor called obstacle; intersection =
  // true obstacles not called floor.
  const long long uni = c.gtObstacle + c.floorCalledObstacle;
  return uni ? double(c.gtObstacle - c.obstacleCalledFloor) / uni : NAN;
}

double meanIoU(const EvalCounts& c) {
  const double f = c.floorUnion ? double(c.floorInter) / c.floorUnion : NAN, o = obstacleIoU(c);
  return (f + o) / 2;
}

std::string formatScoreTable(const std::vector<ScoreRow>& rows, bool withDataset) {
  std::ostringstream o;
  if (withDataset) o << "| data ";
  o << "| detector | floor IoU ≤3 m | obstacle IoU | obstacle called floor | floor called obstacle | contacts (recall) | range "
       "err median | p90 | rel. median | rel. p90 | ms/frame |\n";
  if (withDataset) o << "|---";
  o << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : rows) {
    const EvalSummary& s = r.summary;
    if (withDataset) o << "| " << r.dataset << " ";
    o << "| " << r.config << " | " << num(s.floorIoU, "%.3f") << " | " << num(obstacleIoU(r.counts), "%.3f") << " | "
      << num(100 * s.obstacleCalledFloorRate, "%.1f %%")
      << " | " << num(100 * s.floorCalledObstacleRate, "%.1f %%") << " | " << s.contacts << " ("
      << num(s.contactRecall, "%.2f") << ") | " << num(100 * s.medianAbs_m, "%.1f cm") << " | "
      << num(100 * s.p90Abs_m, "%.1f cm") << " | " << num(100 * s.medianRel, "%.1f %%") << " | "
      << num(100 * s.p90Rel, "%.1f %%") << " | " << num(r.medianTotal_ms, "%.1f") << " |\n";
  }
  return o.str();
}

cv::Mat3b maskOverlay(const cv::Mat& bgr, const cv::Mat& mask, const cv::Mat& unscored) {
  cv::Mat3b out;
  if (bgr.channels() == 1) cv::cvtColor(bgr, out, cv::COLOR_GRAY2BGR);
  else bgr.copyTo(out);
  for (int v = 0; v < out.rows; ++v) {
    cv::Vec3b* o = out.ptr<cv::Vec3b>(v);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(v);
    const uchar* u = unscored.empty() ? nullptr : unscored.ptr<uchar>(v);
    for (int x = 0; x < out.cols; ++x) {
      if (u && u[x]) {
        const uchar g = static_cast<uchar>((o[x][0] + o[x][1] + o[x][2]) / 6 + 90);
        o[x] = {g, g, g};
      } else if (m && m[x] >= 128) {
        o[x] = {static_cast<uchar>(o[x][0] * 0.35), static_cast<uchar>(o[x][1] * 0.35),
                static_cast<uchar>(o[x][2] * 0.35 + 255 * 0.65)};
      }
    }
  }
  return out;
}

cv::Mat3b report_detail::errorOverlay(const cv::Mat& bgr, const cv::Mat& pred, const cv::Mat& label,
                                      const cv::Mat& unscored) {
  cv::Mat3b out = maskOverlay(bgr, cv::Mat(), unscored);
  if (pred.size() != out.size() || label.size() != out.size() || pred.type() != CV_8UC1 || label.type() != CV_8UC1)
    return out;  // nothing to compare: the input alone
  for (int v = 0; v < out.rows; ++v) {
    cv::Vec3b* o = out.ptr<cv::Vec3b>(v);
    const uchar* p = pred.ptr<uchar>(v);
    const uchar* l = label.ptr<uchar>(v);
    const uchar* u = unscored.empty() ? nullptr : unscored.ptr<uchar>(v);
    for (int x = 0; x < out.cols; ++x) {
      if (u && u[x]) continue;
      const bool predObstacle = p[x] >= 128, labelObstacle = l[x] >= 128;
      if (predObstacle == labelObstacle) o[x] = {static_cast<uchar>(o[x][0] / 2), static_cast<uchar>(o[x][1] / 2),
                                                 static_cast<uchar>(o[x][2] / 2)};
      else o[x] = labelObstacle ? cv::Vec3b(0, 230, 255) : cv::Vec3b(255, 90, 0);
    }
  }
  return out;
}

cv::Mat3b tileFigure(const std::vector<std::pair<std::string, cv::Mat>>& tiles, int columns, cv::Size tileSize) {
  columns = std::max(1, std::min<int>(columns, static_cast<int>(std::max<size_t>(1, tiles.size()))));
  const int rows = static_cast<int>((tiles.size() + columns - 1) / columns);
  const int bar = 26, gap = 4;
  cv::Mat3b fig(std::max(1, rows) * (tileSize.height + bar + gap) + gap, columns * (tileSize.width + gap) + gap,
                cv::Vec3b(255, 255, 255));
  for (size_t i = 0; i < tiles.size(); ++i) {
    const int r = static_cast<int>(i) / columns, c = static_cast<int>(i) % columns;
    const int x = gap + c * (tileSize.width + gap), y = gap + r * (tileSize.height + bar + gap);
    cv::Mat t = tiles[i].second;
    cv::Mat3b t3;
    if (t.empty()) t3 = cv::Mat3b(tileSize, cv::Vec3b(200, 200, 200));
    else if (t.channels() == 1) cv::cvtColor(t, t3, cv::COLOR_GRAY2BGR);
    else t3 = t;
    cv::Mat3b rs;
    cv::resize(t3, rs, tileSize, 0, 0, cv::INTER_AREA);
    rs.copyTo(fig(cv::Rect(x, y + bar, tileSize.width, tileSize.height)));
    cv::putText(fig, tiles[i].first, {x + 4, y + bar - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(30, 30, 30), 1,
                cv::LINE_AA);
  }
  return fig;
}

}  // namespace sightline
