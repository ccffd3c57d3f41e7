// rosbridge v2 JSON: odometry parsing of arbitrary text, through the session
// (RosbridgeSession::onBytes calls rosbridge::parseOdometry on the message; the
// harness used to parse each input a second time on its own, which doubled the
// JSON work per input and reached nothing the session's call does not).
// A message is either taken as odometry (finite pose and twist, the session is
// then ready) or discarded, and a discarded malformed one has a reason.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "sightline/robot/rosbridge.hpp"

using namespace sightline::robot;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  RosbridgeSession s;
  s.start(0);
  s.onBytes(data, size, 0.1);
  if (const auto o = s.odometry()) {
    if (!std::isfinite(o->pose.x_m) || !std::isfinite(o->pose.y_m) || !std::isfinite(o->pose.theta_rad) ||
        !std::isfinite(o->twist.v_mps) || !std::isfinite(o->twist.w_radps) || !s.ready())
      std::abort();
  } else if (s.ready()) {
    std::abort();  // ready means odometry has arrived
  }
  if (s.rejectedMessages() > 1 || (s.rejectedMessages() == 1 && s.lastRejection().empty())) std::abort();
  s.tick(0.5);
  return 0;
}
