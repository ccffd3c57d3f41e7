// Camera file (ROS camera_info YAML + mount): whatever the text, parseCameraYaml
// returns a camera or an error message; an accepted camera has usable values.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sightline/geometry/camera_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto r = sightline::parseCameraYaml(text);
  if (r.camera) {
    const auto& c = *r.camera;
    if (c.width <= 0 || c.height <= 0 || !(c.fx > 0) || !(c.fy > 0) || !(c.mount.height_m > 0)) std::abort();
    // A camera accepted from a file survives a write / read round trip.
    if (!sightline::parseCameraYaml(sightline::cameraToYaml(c)).camera) std::abort();
  } else if (r.error.empty()) {
    std::abort();  // refused without a reason
  }
  return 0;
}
