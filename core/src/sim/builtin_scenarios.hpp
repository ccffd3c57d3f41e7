#pragma once
// The built-in scenario files (resources/scenarios/builtin/*.json), embedded at
// build time by core/src/sim/embed_scenarios.cmake. Internal to the sim module.
#include <cstddef>

namespace sightline::sim::detail {

struct EmbeddedScenario {
  const char* name;  // file stem, e.g. "corridor"
  const char* json;  // the file's text
};
extern const EmbeddedScenario kEmbeddedScenarios[];
extern const std::size_t kEmbeddedScenarioCount;

}  // namespace sightline::sim::detail
