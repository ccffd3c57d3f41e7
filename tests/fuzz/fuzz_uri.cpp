// Link URI parser.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sightline/robot/link_uri.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string err;
  sightline::robot::parseLinkUri(std::string(reinterpret_cast<const char*>(data), size), err);
  return 0;
}
