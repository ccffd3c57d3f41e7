#pragma once
// Robot-centred bird's-eye map that keeps evidence between frames using the
// odometry pose of each frame (DESIGN.md: "LocalMap ... odometry-accumulated").
//
// Evidence is kept as log-odds per cell in a grid anchored in the odometry
// frame (axis-aligned there, so moving the robot never resamples the evidence);
// the robot-centred view is extracted from it on demand. Each frame's contacts
// are traced along their rays in that grid — free up to the contact, occupied
// at it, unknown beyond — and every cell a frame touches gets one hit or one
// miss, however many rays cross it. Old evidence decays toward unknown.
// Without odometry the map is the per-frame OccupancyGrid.
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"
#include "sightline/geometry/contact.hpp"
#include "sightline/mapping/occupancy_grid.hpp"

namespace sightline {

struct LocalMapSettings {
  bool accumulate = true;
  double size_m = 6.0, resolution_m = 0.02;
  double hit_logodds = 0.85;        // added to a cell holding a contact
  double miss_logodds = 0.4;        // subtracted from a cell a ray crosses freely
  double clamp_logodds = 3.5;       // |log-odds| never exceeds this
  double decay_per_s = 0.1;         // evidence shrinks by exp(-decay * dt) toward 0 (unknown)
  double occupied_logodds = 0.5;    // log-odds >= this: Occupied
  double free_logodds = 0.3;        // log-odds <= -this: Free
  static LocalMapSettings fromParams(const ParamValues& p);  // the "map.*" keys
};

class LocalMap {
 public:
  // Integrates one frame. `t_s` is the frame's capture time (for decay);
  // `odomPose` its odometry pose; without one the map is that frame's grid.
  void update(const std::vector<FloorContact>& contacts, const std::optional<Pose2D>& odomPose, double t_s,
              const LocalMapSettings& s);
  void reset();  // forget all evidence

  // The robot-centred view at the latest pose: Free/Unknown/Occupied by the
  // thresholds, in OccupancyGrid's layout. A fresh grid (shares no memory).
  OccupancyGrid toOccupancyGrid() const;

  // True when the latest update accumulated (odometry present, accumulation on,
  // map small enough); false when the view is the per-frame grid.
  bool accumulating() const { return accumulating_; }
  // Log-odds of the cell holding odometry-frame point (x, y); 0 outside the map.
  double logOddsAtOdom(double x_m, double y_m) const;
  // Same for a point in the robot frame of the latest pose.
  double logOddsAtRobot(double x_m, double y_m) const;

  // Accumulation is refused above this many cells in the internal grid (memory).
  static constexpr long long kMaxInternalCells = 4096LL * 4096LL;

 private:
  // (Re)allocates on a size/resolution change, anchored at (x, y); false if too large.
  bool ensureGrid(const LocalMapSettings& s, double x_m, double y_m);
  void recentre(double x_m, double y_m);            // shift the anchor under the robot
  void traceFree(double x0, double y0, double x1, double y1);  // marks the cells crossed as free
  void mark(int row, int col, std::uint8_t what);
  bool odomCell(double x_m, double y_m, int& row, int& col) const;

  LocalMapSettings s_;
  bool accumulating_ = false;
  OccupancyGrid frameGrid_;  // per-frame fallback

  // Internal grid: row j covers odometry y in [oy + j res, oy + (j+1) res),
  // column i covers odometry x in [ox + i res, ox + (i+1) res).
  cv::Mat1f logOdds_;
  cv::Mat1b marks_;                  // this frame's observation per cell: 0 none, 1 free, 2 occupied
  std::vector<int> touched_;         // indices marked this frame
  double ox_ = 0, oy_ = 0;           // odometry-frame corner of the internal grid
  double anchorX_ = 0, anchorY_ = 0; // odometry point at the internal grid's centre
  double margin_m_ = 0;              // robot may stray this far from the anchor before a recentre
  int viewCells_ = 0;
  double gridRes_m_ = 0;
  Pose2D pose_;
  std::optional<double> lastT_s_;
};

}  // namespace sightline
