#include "sightline/mapping/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ray_trace.hpp"

namespace sightline {

OccupancyGrid::OccupancyGrid(double size_m, double resolution_m) : size_(size_m), res_(resolution_m) {
  if (!(size_m > 0) || !(resolution_m > 0) || size_m / resolution_m > 10000)
    throw std::invalid_argument("occupancy grid: size and resolution must be positive (at most 10000 cells a side)");
  const int n = std::max(1, static_cast<int>(std::lround(size_m / resolution_m)));
  size_ = n * resolution_m;
  cells_.create(n, n);
  clear();
}

bool OccupancyGrid::cellOf(double x_m, double y_m, int& row, int& col) const {
  if (cells_.empty()) return false;
  const double half = size_ / 2;
  const double r = std::floor((half - x_m) / res_), c = std::floor((half - y_m) / res_);
  if (!(r >= 0 && r < cells_.rows && c >= 0 && c < cells_.cols)) return false;
  row = static_cast<int>(r);
  col = static_cast<int>(c);
  return true;
}

void OccupancyGrid::cellCentre(int row, int col, double& x_m, double& y_m) const {
  x_m = size_ / 2 - (row + 0.5) * res_;
  y_m = size_ / 2 - (col + 0.5) * res_;
}

OccupancyGrid::Cell OccupancyGrid::at(double x_m, double y_m) const {
  int r, c;
  if (!cellOf(x_m, y_m, r, c)) return Unknown;
  return static_cast<Cell>(cells_(r, c));
}

void OccupancyGrid::clear() {
  if (!cells_.empty()) cells_.setTo(Unknown);
}

void OccupancyGrid::integrate(const std::vector<FloorContact>& contacts) {
  if (cells_.empty()) return;
  // Free space first, then obstacles, so that a ray of one column passing
  // through the contact cell of its neighbour cannot erase that obstacle.
  // Neighbouring image columns often give rays that start and end in the same
  // cells; the first of such a run marks what the others would.
  int prev[5] = {-1, -1, -1, -1, -1};  // start row, col, end row, col, hit
  for (const auto& c : contacts) {
    int key[5] = {-1, -1, -1, -1, c.hit ? 1 : 0};
    const bool inside = cellOf(c.nearest.x_m, c.nearest.y_m, key[0], key[1]) && cellOf(c.point.x_m, c.point.y_m, key[2], key[3]);
    if (inside && std::equal(key, key + 5, prev)) continue;
    std::copy(key, key + 5, prev);
    int endRow = -1, endCol = -1;
    if (c.hit) cellOf(c.point.x_m, c.point.y_m, endRow, endCol);
    // Grid units: column from the left (+y) edge, row from the far (+x) edge.
    const double half = size_ / 2;
    detail::traceCells((half - c.nearest.y_m) / res_, (half - c.nearest.x_m) / res_, (half - c.point.y_m) / res_,
                       (half - c.point.x_m) / res_, cells_.cols, [&](int col, int r) {
                         if (r == endRow && col == endCol) return;  // the contact cell itself is not free
                         cells_(r, col) = Free;  // new evidence of free space replaces what was there
                       });
  }
  for (const auto& c : contacts) {
    int r, col;
    if (c.hit && cellOf(c.point.x_m, c.point.y_m, r, col)) cells_(r, col) = Occupied;
  }
}

std::vector<ParamSpec> mappingParams() {
  const std::string g = "Local map";
  return {
      {"map.size_m", "Map size", "m", ParamType::Double, 6.0, 1.0, 40.0, 0.5,
       "Side of the square robot-centred bird's-eye grid.", g, {}},
      {"map.resolution_m", "Cell size", "m", ParamType::Double, 0.02, 0.005, 0.5, 0.005,
       "Side of one grid cell.", g, {}},
      {"map.accumulate", "Accumulate over odometry", "", ParamType::Bool, 1, 0, 1, 1,
       "Keep evidence between frames, placed by each frame's odometry pose; off (or without odometry) "
       "the map shows the current frame only.", g, {}},
      {"map.hit_logodds", "Hit log-odds", "", ParamType::Double, 0.85, 0.01, 5.0, 0.05,
       "Added to a cell holding a floor contact in a frame.", g, {}},
      {"map.miss_logodds", "Miss log-odds", "", ParamType::Double, 0.4, 0.01, 5.0, 0.05,
       "Subtracted from a cell a ray crosses freely in a frame.", g, {}},
      {"map.clamp_logodds", "Log-odds limit", "", ParamType::Double, 3.5, 0.1, 20.0, 0.1,
       "A cell's log-odds stays within plus/minus this, so that a change in the scene is seen again "
       "after a few frames.", g, {}},
      {"map.decay_per_s", "Evidence decay", "1/s", ParamType::Double, 0.2, 0.0, 10.0, 0.05,
       "Old evidence fades toward unknown: log-odds are multiplied by exp(-decay * elapsed seconds). "
       "0 keeps it for ever.", g, {}},
      {"map.occupied_logodds", "Occupied threshold", "", ParamType::Double, 0.5, 0.01, 10.0, 0.05,
       "A cell with log-odds at or above this is shown occupied.", g, {}},
      {"map.free_logodds", "Free threshold", "", ParamType::Double, 0.3, 0.01, 10.0, 0.05,
       "A cell with log-odds at or below minus this is shown free.", g, {}},
  };
}

}  // namespace sightline
