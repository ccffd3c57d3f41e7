// Scenario JSON: parseScenarioJson returns a scenario or an error message,
// never crashes; an accepted scenario survives a write / read round trip.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sightline/sim/world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string err;
  const auto s = sightline::sim::parseScenarioJson(text, err);
  if (!s) {
    if (err.empty()) std::abort();
    return 0;
  }
  std::string err2;
  if (!sightline::sim::parseScenarioJson(sightline::sim::scenarioToJson(*s), err2)) std::abort();
  return 0;
}
