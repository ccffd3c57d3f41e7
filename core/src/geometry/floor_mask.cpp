#include "sightline/geometry/floor_mask.hpp"

namespace sightline {

cv::Mat1b floorVisibleMask(const GroundModel& g, double maxRange_m) {
  cv::Mat1b m(g.height(), g.width(), uchar(0));
  for (int v = 0; v < g.height(); ++v) {
    uchar* row = m.ptr<uchar>(v);
    for (int u = 0; u < g.width(); ++u)
      if (g.seesFloor(u, v) && g.floorAtPixel(u, v).range_m() <= maxRange_m) row[u] = 255;
  }
  return m;
}

}  // namespace sightline
