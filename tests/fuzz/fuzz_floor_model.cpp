// Learned floor model (cv::FileStorage YAML or JSON, `learn-floor --out`):
// ColourFloorModel::load reads it from a file, so each input is written to a
// temporary file first (the first byte picks .yml or .json). A refused file
// leaves the model as it was; an accepted one is finite.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "sightline/perception/detectors.hpp"

namespace {
std::string tempPath(const char* ext) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/sightline-fuzz-floor-" + std::to_string(::getpid()) + ext;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const std::string yml = tempPath(".yml"), json = tempPath(".json");
  const std::string& path = (data[0] & 1) ? json : yml;
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  sightline::ColourFloorModel m;
  m.mean = {0.25f, 0.5f, 0.75f};
  const std::string err = m.load(path);
  if (!err.empty()) {
    if (m.valid || m.mean[0] != 0.25f) std::abort();  // the previous model is kept
    return 0;
  }
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(m.mean[k]) || !std::isfinite(m.variance[k])) std::abort();
  return 0;
}
