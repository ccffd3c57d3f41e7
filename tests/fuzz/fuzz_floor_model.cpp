// Learned floor model (cv::FileStorage YAML or JSON, `learn-floor --out`):
// ColourFloorModel::load reads it from a file (there is no in-memory reader),
// so each input is written to a temporary file first (the first byte picks
// .yml or .json). A refused file leaves the model as it was; an accepted one
// is finite.
// The files live in $TMPDIR if set, else in /dev/shm (memory) when it exists,
// else /tmp: on a disk's /tmp about half of each input's CPU time went to the
// kernel (truncating, writing back to the device), and the target ran 1.6x
// slower (perf, docs/reliability.md).
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "sightline/perception/detectors.hpp"

namespace {
std::string tempDir() {
  const char* dir = std::getenv("TMPDIR");
  if (dir && *dir) return dir;
  std::error_code ec;
  return std::filesystem::is_directory("/dev/shm", ec) ? "/dev/shm" : "/tmp";
}
// The two files, removed again when the fuzzer exits normally.
struct TempFiles {
  std::string yml = tempDir() + "/sightline-fuzz-floor-" + std::to_string(::getpid()) + ".yml";
  std::string json = yml.substr(0, yml.size() - 4) + ".json";
  ~TempFiles() {
    std::remove(yml.c_str());
    std::remove(json.c_str());
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const TempFiles files;
  const std::string& path = (data[0] & 1) ? files.json : files.yml;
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
