// Learned floor model (cv::FileStorage YAML or JSON, `learn-floor --out`): the
// input is the text of a model file, given to ColourFloorModel::loadText (what
// load() calls once it has read the file; OpenCV tells YAML from JSON by the
// first bytes). A refused text has a message naming the file and leaves the model as it was;
// an accepted one is finite.
// Until Dec 24 the loader read only from a path, so each input was written to
// a file first (in /dev/shm) and its first byte picked .yml or .json: the file
// and the second read by OpenCV were ~half of the CPU time (docs/reliability.md).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sightline/perception/detectors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  sightline::ColourFloorModel m;
  m.mean = {0.25f, 0.5f, 0.75f};
  const std::string err = m.loadText(text, "fuzz.yml");
  if (!err.empty()) {
    if (err.find("'fuzz.yml'") == std::string::npos) std::abort();  // the message names the file
    if (m.valid || m.mean[0] != 0.25f) std::abort();  // the previous model is kept
    return 0;
  }
  if (!m.valid) std::abort();
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(m.mean[k]) || !std::isfinite(m.variance[k])) std::abort();
  return 0;
}
