#pragma once
// Robot-centred bird's-eye occupancy grid built from floor contacts: free along
// each column's ray up to the contact, occupied at it, unknown beyond.
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/params.hpp"
#include "sightline/geometry/contact.hpp"

namespace sightline {

class OccupancyGrid {
 public:
  enum Cell : unsigned char { Free = 0, Unknown = 128, Occupied = 255 };
  OccupancyGrid() = default;
  OccupancyGrid(double size_m, double resolution_m);  // square, robot at the centre

  double resolution_m() const { return res_; }
  double size_m() const { return size_; }
  int cellsPerSide() const { return cells_.rows; }
  // Cell holding robot-frame point (x, y); false if outside.
  bool cellOf(double x_m, double y_m, int& row, int& col) const;
  // Centre of a cell in the robot frame. Row 0 is the far (+x) edge, column 0 the left (+y) edge,
  // so the image of `cells()` is the bird's-eye view with forward up.
  void cellCentre(int row, int col, double& x_m, double& y_m) const;
  Cell at(double x_m, double y_m) const;
  const cv::Mat1b& cells() const { return cells_; }
  cv::Mat1b& cells() { return cells_; }

  void clear();
  void integrate(const std::vector<FloorContact>& contacts);

 private:
  double size_ = 0, res_ = 0;
  cv::Mat1b cells_;
};

std::vector<ParamSpec> mappingParams();

}  // namespace sightline
