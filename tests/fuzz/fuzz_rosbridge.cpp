// rosbridge v2 JSON: odometry parsing of arbitrary text.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sightline/robot/rosbridge.hpp"

using namespace sightline::robot;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  rosbridge::parseOdometry(text, "/odom");
  RosbridgeSession s;
  s.start(0);
  s.onBytes(data, size, 0.1);
  s.tick(0.5);
  return 0;
}
