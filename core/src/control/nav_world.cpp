#include "sightline/control/nav_world.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace sightline {
namespace {
constexpr double kFar_m = 100.0;
}

void NavWorld::build(const OccupancyGrid& grid, const LocalMap* localMap, double minLogOdds,
                     const std::vector<FloorPoint>& extraObstacles, double clearRadius_m,
                     const std::function<bool(double, double)>& reject) {
  grid_ = grid;
  points_.clear();
  mapPoints_ = 0;
  const cv::Mat1b& cells = grid.cells();
  if (cells.empty()) {
    obstacles_.release();
    dist_m_.release();
    return;
  }
  obstacles_.create(cells.size());
  obstacles_.setTo(0);
  const bool persist = localMap && localMap->accumulating() && minLogOdds > 0;
  const double clear2 = clearRadius_m * clearRadius_m;
  for (int r = 0; r < cells.rows; ++r) {
    const unsigned char* c = cells.ptr<unsigned char>(r);
    for (int col = 0; col < cells.cols; ++col) {
      if (c[col] != OccupancyGrid::Occupied) continue;
      double x, y;
      grid.cellCentre(r, col, x, y);
      if (x * x + y * y < clear2) continue;
      if (persist && localMap->logOddsAtRobot(x, y) < minLogOdds) continue;
      if (reject && reject(x, y)) continue;
      obstacles_(r, col) = 255;
      points_.push_back({x, y});
    }
  }
  mapPoints_ = points_.size();
  for (const FloorPoint& p : extraObstacles) {
    int r, col;
    if (p.x_m * p.x_m + p.y_m * p.y_m < clear2 || !grid.cellOf(p.x_m, p.y_m, r, col)) continue;
    if (!obstacles_(r, col)) points_.push_back(p);
    obstacles_(r, col) = 255;
  }
  // Distance (in cells) from every cell to the nearest obstacle cell.
  if (points_.empty()) {
    dist_m_ = cv::Mat1f(cells.size(), static_cast<float>(kFar_m));
    return;
  }
  cv::compare(obstacles_, 0, notObstacle_, cv::CMP_EQ);
  cv::distanceTransform(notObstacle_, distCells_, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  distCells_.convertTo(dist_m_, CV_32F, grid.resolution_m());
}

double NavWorld::clearance(double x_m, double y_m) const {
  int r, c;
  if (dist_m_.empty() || !grid_.cellOf(x_m, y_m, r, c)) return kFar_m;
  // A cell's distance is centre to centre; an obstacle cell reaches half a cell closer.
  return std::max(0.0, dist_m_(r, c) - 0.5 * grid_.resolution_m());
}

bool NavWorld::isFree(double x_m, double y_m) const { return grid_.at(x_m, y_m) == OccupancyGrid::Free; }

bool NavWorld::isObstacle(double x_m, double y_m) const {
  int r, c;
  return !obstacles_.empty() && grid_.cellOf(x_m, y_m, r, c) && obstacles_(r, c);
}

std::vector<Pose2D> arcSamples(const Twist& cmd, double length_m, double step_m) {
  std::vector<Pose2D> out;
  const double dir = cmd.v_mps < 0 ? -1.0 : 1.0;
  const double k = std::abs(cmd.v_mps) > 1e-6 ? cmd.w_radps / cmd.v_mps : 0.0;  // curvature (1/m, signed by motion)
  const int n = std::max(1, static_cast<int>(std::ceil(length_m / step_m)));
  for (int i = 0; i <= n; ++i) {
    const double s = std::min(length_m, i * step_m);
    Pose2D p;
    if (std::abs(k) < 1e-6) {
      p.x_m = dir * s;
    } else {
      // Unicycle arc: heading changes by k per metre travelled (signed with the direction).
      const double th = k * dir * s;
      p.x_m = std::sin(th) / k;
      p.y_m = (1 - std::cos(th)) / k;
      p.theta_rad = th;
    }
    out.push_back(p);
  }
  return out;
}

double NavWorld::sweep(const Twist& cmd, double radius_m, double maxDist_m) const {
  if (dist_m_.empty()) return maxDist_m;
  if (std::abs(cmd.v_mps) < 1e-6) return clearance(0, 0) < radius_m ? 0.0 : maxDist_m;
  const double step = std::max(0.01, grid_.resolution_m());
  // Starting already inside the margin (beside a wall): any motion that does
  // not bring the footprint closer is allowed, so the robot can leave.
  const double c0 = clearance(0, 0);
  const double limit = c0 < radius_m ? std::max(0.0, c0 - 0.01) : radius_m;
  const auto pts = arcSamples(cmd, maxDist_m, step);
  for (size_t i = 1; i < pts.size(); ++i)
    if (clearance(pts[i].x_m, pts[i].y_m) < limit) return std::max(0.0, (static_cast<double>(i) - 1) * step);
  return maxDist_m;
}

double NavWorld::rayClear(double bearing_rad, double radius_m, double maxDist_m) const {
  if (dist_m_.empty()) return maxDist_m;
  const double step = std::max(0.01, grid_.resolution_m());
  const double c = std::cos(bearing_rad), s = std::sin(bearing_rad);
  const double c0 = clearance(0, 0);
  const double limit = c0 < radius_m ? std::max(0.0, c0 - 0.01) : radius_m;
  for (double d = step; d <= maxDist_m; d += step)
    if (clearance(d * c, d * s) < limit) return std::max(0.0, d - step);
  return maxDist_m;
}

double NavWorld::knownFreeFraction(const Twist& cmd, double halfWidth_m, double length_m) const {
  if (grid_.cells().empty()) return 0;
  const double step = std::max(0.02, grid_.resolution_m());
  const auto pts = arcSamples(Twist{cmd.v_mps >= 0 ? 1.0 : -1.0, std::abs(cmd.v_mps) > 1e-6 ? cmd.w_radps / std::abs(cmd.v_mps) : 0.0},
                              length_m, step);
  int total = 0, free = 0;
  for (const Pose2D& p : pts) {
    const double nx = -std::sin(p.theta_rad), ny = std::cos(p.theta_rad);  // left normal
    for (double o = -halfWidth_m; o <= halfWidth_m + 1e-9; o += step) {
      ++total;
      free += isFree(p.x_m + o * nx, p.y_m + o * ny);
    }
  }
  return total ? static_cast<double>(free) / total : 0.0;
}

double NavWorld::verifiedTravel(const Twist& cmd, double halfWidth_m, double unseen_m, double maxDist_m) const {
  if (grid_.cells().empty()) return 0;
  const double step = std::max(0.02, grid_.resolution_m());
  const auto pts = arcSamples(Twist{cmd.v_mps >= 0 ? 1.0 : -1.0, std::abs(cmd.v_mps) > 1e-6 ? cmd.w_radps / std::abs(cmd.v_mps) : 0.0},
                              maxDist_m, step);
  for (size_t i = 0; i < pts.size(); ++i) {
    const double s = std::min(maxDist_m, static_cast<double>(i) * step);
    if (s < unseen_m) continue;
    const Pose2D& p = pts[i];
    const double nx = -std::sin(p.theta_rad), ny = std::cos(p.theta_rad);
    int free = 0;
    for (double o : {-0.5 * halfWidth_m, 0.0, 0.5 * halfWidth_m}) free += isFree(p.x_m + o * nx, p.y_m + o * ny);
    if (free < 2) return s;
  }
  return maxDist_m;
}

}  // namespace sightline
