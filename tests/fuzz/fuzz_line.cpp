// ros_arduino_bridge line protocol: line splitting, number parsing, odometry.
#include <cstddef>
#include <cstdint>

#include "sightline/robot/line_protocol.hpp"

using namespace sightline::robot;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  LineConfig c;
  c.startupWait_s = 0;
  LineProtocolSession s(c);
  s.start(0);
  s.tick(0);
  static const char baud[] = "57600\r\n";
  s.onBytes(reinterpret_cast<const std::uint8_t*>(baud), sizeof baud - 1, 0);
  s.onBytes(data, size, 0.1);
  s.tick(0.2);
  s.takeOutgoing();
  return 0;
}
