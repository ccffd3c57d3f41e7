#include "sightline/common/types.hpp"

#include <chrono>

namespace sightline {
double monotonicSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}
}  // namespace sightline
