#pragma once
// The simulator session the GUI tests open when they need frames, not a
// picture: in-process link, 160x120 camera (fast on a loaded CI machine).
#include "sightline/widgets/session.hpp"

namespace sightline::test {

inline gui::SessionOptions smallSimOptions() {
  gui::SessionOptions o;
  o.simLink = "direct";
  o.width = 160;
  o.height = 120;
  return o;
}

}  // namespace sightline::test
