#pragma once
// A floor contact for the mapping tests: a ray from (x0, y0) (the nearest floor
// seen) to (x1, y1), which is an obstacle when hit.
#include "sightline/geometry/contact.hpp"

namespace sightline::test {

inline FloorContact ray(double x0, double y0, double x1, double y1, bool hit) {
  FloorContact c;
  c.nearest = {x0, y0};
  c.point = {x1, y1};
  c.hit = hit;
  return c;
}

}  // namespace sightline::test
