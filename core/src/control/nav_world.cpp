#include "sightline/control/nav_world.hpp"

#include <algorithm>
#include <cmath>


namespace sightline {
namespace {
constexpr double kFar_m = 100.0;

// Meijster, Roerdink & Hesselink's exact Euclidean distance transform in
// integer squared distances (cells^2) to the nearest non-zero cell of
// `obstacles`: a vertical pass per column, then the lower envelope of the
// parabolas (x - i)^2 + g(i)^2 along each row. Same distances as OpenCV's
// DIST_MASK_PRECISE, at a fraction of its cost (no floats, no per-row
// allocation); a cell with no obstacle anywhere gets `inf`^2.
void exactDistanceSquared(const cv::Mat1b& obstacles, cv::Mat1i& d2, std::vector<int>& scratch) {
  const int rows = obstacles.rows, cols = obstacles.cols;
  const int inf = rows + cols;  // larger than any distance in the grid
  d2.create(rows, cols);
  // Vertical distance per column, down then up (rows as the outer loop: contiguous).
  for (int r = 0; r < rows; ++r) {
    const uchar* o = obstacles.ptr<uchar>(r);
    int* g = d2.ptr<int>(r);
    const int* up = r > 0 ? d2.ptr<int>(r - 1) : nullptr;
    for (int c = 0; c < cols; ++c) g[c] = o[c] ? 0 : (up ? std::min(up[c] + 1, inf) : inf);
  }
  for (int r = rows - 2; r >= 0; --r) {
    int* g = d2.ptr<int>(r);
    const int* down = d2.ptr<int>(r + 1);
    for (int c = 0; c < cols; ++c) g[c] = std::min(g[c], down[c] + 1);
  }
  // Along each row: the lower envelope of the parabolas rooted at each column.
  scratch.resize(static_cast<size_t>(3 * cols));
  int* s = scratch.data();             // roots of the envelope's parabolas
  int* t = s + cols;                   // where each takes over
  int* g2 = t + cols;                  // the row's squared vertical distances
  for (int r = 0; r < rows; ++r) {
    int* out = d2.ptr<int>(r);
    int minG = inf;
    for (int c = 0; c < cols; ++c) {
      g2[c] = out[c] * out[c];
      minG = std::min(minG, out[c]);
    }
    if (minG >= inf) {  // no obstacle in the grid at all: nothing to do on this row
      for (int c = 0; c < cols; ++c) out[c] = inf * inf;
      continue;
    }
    const auto f = [&](int x, int i) { return (x - i) * (x - i) + g2[i]; };
    // First column where parabola u lies below parabola i (i < u).
    const auto sep = [&](int i, int u) {
      const int num = u * u - i * i + g2[u] - g2[i], den = 2 * (u - i);
      return num >= 0 ? num / den : -((-num + den - 1) / den);  // floor division
    };
    int q = 0;
    s[0] = 0;
    t[0] = 0;
    for (int u = 1; u < cols; ++u) {
      while (q >= 0 && f(t[q], s[q]) > f(t[q], u)) --q;
      if (q < 0) {
        q = 0;
        s[0] = u;
      } else {
        const int w = 1 + sep(s[q], u);
        if (w < cols) {
          ++q;
          s[q] = u;
          t[q] = w;
        }
      }
    }
    for (int u = cols - 1; u >= 0; --u) {
      out[u] = f(u, s[q]);
      if (u == t[q]) --q;
    }
  }
}
}  // namespace

void NavWorld::build(const OccupancyGrid& grid, const LocalMap* localMap, double minLogOdds,
                     const std::vector<FloorPoint>& extraObstacles, double clearRadius_m,
                     const std::function<bool(double, double)>& reject) {
  grid_ = grid;
  points_.clear();
  mapPoints_ = 0;
  const cv::Mat1b& cells = grid.cells();
  hasObstacles_ = false;
  if (cells.empty()) {
    obstacles_.release();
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
  // Squared distance (in cells) from every cell to the nearest obstacle cell.
  hasObstacles_ = !points_.empty();
  if (hasObstacles_) exactDistanceSquared(obstacles_, dist2_, scratch_);
}

double NavWorld::clearance(double x_m, double y_m) const {
  int r, c;
  if (!hasObstacles_ || dist2_.empty() || !grid_.cellOf(x_m, y_m, r, c)) return kFar_m;
  // A cell's distance is centre to centre; an obstacle cell reaches half a cell closer.
  return std::max(0.0, (std::sqrt(static_cast<double>(dist2_(r, c))) - 0.5) * grid_.resolution_m());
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
  if (obstacles_.empty()) return maxDist_m;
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
