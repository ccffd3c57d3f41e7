#include "sightline/robot/robot_link.hpp"

namespace sightline {
const char* toString(LinkState s) {
  switch (s) {
    case LinkState::Disconnected: return "disconnected";
    case LinkState::Connecting: return "connecting";
    case LinkState::Connected: return "connected";
    case LinkState::Lost: return "lost";
  }
  return "?";
}
}  // namespace sightline
