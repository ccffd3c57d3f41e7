#include "sightline/control/nav_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>


namespace sightline {
namespace {
constexpr double kFar_m = 100.0;

}  // namespace

void NavWorld::build(const OccupancyGrid& grid, const LocalMap* localMap, double minLogOdds,
                     const std::vector<FloorPoint>& extraObstacles, double clearRadius_m,
                     const std::function<bool(double, double)>& reject) {
  grid_ = grid;
  points_.clear();
  mapPoints_ = 0;
  const cv::Mat1b& cells = grid.cells();
  if (cells.empty()) {
    obstacles_.release();
    cellsByBucket_.clear();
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
  indexObstacleCells();
}

// The obstacle cells sorted into square buckets (counting sort), so that a
// clearance query looks only at the buckets its search square overlaps.
void NavWorld::indexObstacleCells() {
  const int rows = obstacles_.rows, cols = obstacles_.cols;
  bucketRows_ = (rows + kBucket - 1) / kBucket;
  bucketCols_ = (cols + kBucket - 1) / kBucket;
  bucketStart_.assign(static_cast<size_t>(bucketRows_) * bucketCols_ + 1, 0);
  cellsByBucket_.clear();
  const auto bucketOf = [&](int r, int c) { return static_cast<size_t>(r / kBucket) * bucketCols_ + c / kBucket; };
  for (int r = 0; r < rows; ++r) {
    const uchar* o = obstacles_.ptr<uchar>(r);
    for (int c = 0; c < cols; ++c)
      if (o[c]) ++bucketStart_[bucketOf(r, c) + 1];
  }
  for (size_t b = 1; b < bucketStart_.size(); ++b) bucketStart_[b] += bucketStart_[b - 1];
  cellsByBucket_.resize(static_cast<size_t>(bucketStart_.back()));
  std::vector<int>& next = fillScratch_;
  next.assign(bucketStart_.begin(), bucketStart_.end() - 1);
  for (int r = 0; r < rows; ++r) {
    const uchar* o = obstacles_.ptr<uchar>(r);
    for (int c = 0; c < cols; ++c)
      if (o[c]) cellsByBucket_[static_cast<size_t>(next[bucketOf(r, c)]++)] = cv::Point(c, r);
  }
}

// Smallest squared centre distance (cells^2) from cell (r, c) to an obstacle
// cell inside the square of half-size `reach` cells around it; INT_MAX if none.
int NavWorld::nearestObstacle2(int r, int c, int reach) const {
  const int r0 = std::max(0, r - reach) / kBucket, r1 = std::min(obstacles_.rows - 1, r + reach) / kBucket;
  const int c0 = std::max(0, c - reach) / kBucket, c1 = std::min(obstacles_.cols - 1, c + reach) / kBucket;
  int best = std::numeric_limits<int>::max();
  for (int br = r0; br <= r1; ++br) {
    const int* start = bucketStart_.data() + static_cast<size_t>(br) * bucketCols_;
    for (int k = start[c0]; k < start[c1 + 1]; ++k) {  // buckets c0..c1 of this bucket row are contiguous
      const cv::Point& q = cellsByBucket_[static_cast<size_t>(k)];
      best = std::min(best, (q.y - r) * (q.y - r) + (q.x - c) * (q.x - c));
    }
  }
  return best;
}

double NavWorld::clearance(double x_m, double y_m, double upTo_m) const {
  int r, c;
  if (cellsByBucket_.empty() || !grid_.cellOf(x_m, y_m, r, c)) return std::min(kFar_m, upTo_m);
  const double res = grid_.resolution_m();
  // A cell's distance is centre to centre; an obstacle cell reaches half a cell
  // closer: clearance < upTo exactly when the centre distance is below `limit` cells.
  const double limit = std::min(upTo_m, kFar_m) / res + 0.5;
  const int reach = static_cast<int>(std::min(std::ceil(limit), static_cast<double>(obstacles_.rows + obstacles_.cols)));
  const int best = nearestObstacle2(r, c, reach);
  if (best == std::numeric_limits<int>::max()) return std::min(kFar_m, upTo_m);
  const double d = std::sqrt(static_cast<double>(best));
  return d < limit ? std::max(0.0, (d - 0.5) * res) : std::min(kFar_m, upTo_m);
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
  if (obstacles_.empty()) return maxDist_m;
  if (std::abs(cmd.v_mps) < 1e-6) return clearance(0, 0, radius_m) < radius_m ? 0.0 : maxDist_m;
  const double step = std::max(0.01, grid_.resolution_m());
  // Starting already inside the margin (beside a wall): any motion that does
  // not bring the footprint closer is allowed, so the robot can leave.
  const double c0 = clearance(0, 0, radius_m);
  const double limit = c0 < radius_m ? std::max(0.0, c0 - 0.01) : radius_m;
  const auto pts = arcSamples(cmd, maxDist_m, step);
  for (size_t i = 1; i < pts.size(); ++i)
    if (clearance(pts[i].x_m, pts[i].y_m, limit) < limit) return std::max(0.0, (static_cast<double>(i) - 1) * step);
  return maxDist_m;
}

double NavWorld::rayClear(double bearing_rad, double radius_m, double maxDist_m) const {
  if (obstacles_.empty()) return maxDist_m;
  const double step = std::max(0.01, grid_.resolution_m());
  const double c = std::cos(bearing_rad), s = std::sin(bearing_rad);
  const double c0 = clearance(0, 0, radius_m);
  const double limit = c0 < radius_m ? std::max(0.0, c0 - 0.01) : radius_m;
  for (double d = step; d <= maxDist_m; d += step)
    if (clearance(d * c, d * s, limit) < limit) return std::max(0.0, d - step);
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
