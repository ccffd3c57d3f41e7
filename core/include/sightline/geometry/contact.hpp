#pragma once
#include "sightline/geometry/ground_model.hpp"

namespace sightline {

// Where one image column's view of the floor ends: at the lowest obstacle
// pixel (hit = true) or at the maximum range with no obstacle (hit = false).
struct FloorContact {
  int column = 0;
  int row = 0;          // image row of the contact (or of the max-range point)
  FloorPoint point;     // floor point of the contact in the robot frame
  FloorPoint nearest;   // floor point of the column's bottom-most visible pixel (start of free space)
  bool hit = false;
  double range_m() const { return point.range_m(); }
  double bearing_rad() const { return point.bearing_rad(); }
};

}  // namespace sightline
