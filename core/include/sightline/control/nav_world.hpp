#pragma once
// The obstacles the planners and the assisted brake steer by, built once per
// frame from the robot-centred local map: map cells held occupied with enough
// evidence (persistence), plus extra points (the host's short memory of near
// obstacles, bumps). The obstacle cells are indexed in square buckets, so the
// clearance at a point (sweeping the circular footprint along an arc is one
// per step) looks only at the obstacles near it.
#include <functional>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/types.hpp"
#include "sightline/geometry/ground_model.hpp"
#include "sightline/mapping/local_map.hpp"
#include "sightline/mapping/occupancy_grid.hpp"

namespace sightline {

class NavWorld {
 public:
  // `minLogOdds`: an Occupied cell counts only if the LocalMap holds at least
  // this much evidence there (ignored when `localMap` is null or not
  // accumulating). Obstacle cells inside `clearRadius_m` of the robot centre are
  // dropped: the robot stands there, so they are noise.
  // `reject` (optional) drops further map cells (robot-frame centre -> true to drop).
  void build(const OccupancyGrid& grid, const LocalMap* localMap, double minLogOdds,
             const std::vector<FloorPoint>& extraObstacles, double clearRadius_m,
             const std::function<bool(double, double)>& reject = {});
  bool empty() const { return obstacles_.empty(); }

  // Distance (m) from robot-frame point (x, y) to the nearest obstacle; large
  // when none. Exact (cell centre to the nearest obstacle cell's edge) when it
  // is below `upTo_m`; otherwise `upTo_m` — the cost grows with `upTo_m`, so
  // threshold tests (sweep, rayClear) pass their threshold.
  double clearance(double x_m, double y_m, double upTo_m = 1e9) const;
  bool isFree(double x_m, double y_m) const;     // the map has free evidence there
  bool isObstacle(double x_m, double y_m) const;
  // How far (m, arc length) the footprint of `radius_m` can travel along the arc
  // of `cmd` (only its sign of v and the curvature w/v matter) before it comes
  // within `radius_m` of an obstacle; `maxDist_m` if never. v = 0: 0 if the
  // footprint already touches, else maxDist_m (a disc turning in place sweeps nothing).
  double sweep(const Twist& cmd, double radius_m, double maxDist_m) const;
  // Straight ray from the robot centre at `bearing_rad`: same as sweep along that line.
  double rayClear(double bearing_rad, double radius_m, double maxDist_m) const;
  // Fraction of the footprint-wide path of `cmd` over its first `length_m` that the map holds free.
  double knownFreeFraction(const Twist& cmd, double halfWidth_m, double length_m) const;

  // How far (m, arc length from the robot centre) the map has verified the
  // footprint-wide path of `cmd` as free floor: the first sample at or beyond
  // `unseen_m` (the blind zone under the camera, allowed to be unknown) where
  // fewer than two of three points across the path (centre, +-halfWidth/2)
  // are Free; `maxDist_m` if none.
  double verifiedTravel(const Twist& cmd, double halfWidth_m, double unseen_m, double maxDist_m) const;

  const cv::Mat1b& obstacles() const { return obstacles_; }  // 255 obstacle, grid layout
  const OccupancyGrid& grid() const { return grid_; }
  // Robot-frame centres of the obstacle cells (for planners that list them).
  // The map's cells come first, then the extra points.
  const std::vector<FloorPoint>& obstaclePoints() const { return points_; }
  size_t mapPointCount() const { return mapPoints_; }

 private:
  OccupancyGrid grid_;
  cv::Mat1b obstacles_;
  // The obstacle cells (x = column, y = row) sorted by square bucket of
  // kBucket x kBucket cells; bucket b's are cellsByBucket_[bucketStart_[b] ..
  // bucketStart_[b + 1]), buckets row-major.
  static constexpr int kBucket = 8;
  int bucketRows_ = 0, bucketCols_ = 0;
  std::vector<int> bucketStart_, fillScratch_;
  std::vector<cv::Point> cellsByBucket_;
  void indexObstacleCells();
  int nearestObstacle2(int row, int col, int reach) const;
  std::vector<FloorPoint> points_;
  size_t mapPoints_ = 0;
};

// Points along the arc of (sign(v), w/v) every `step_m`, starting at the robot centre.
std::vector<Pose2D> arcSamples(const Twist& cmd, double length_m, double step_m);

}  // namespace sightline
