// Pose file (frame,t_s,x_m,y_m,theta_rad): parsed poses or a message naming
// the line; accepted poses are finite and consecutively numbered.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "sightline/common/pose_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<sightline::TimedPose> poses;
  const std::string err = sightline::parsePoseFile(text, "poses.csv", poses);
  if (err.empty()) {
    if (poses.empty()) std::abort();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const auto& p = poses[i];
      if (!std::isfinite(p.t_s) || !std::isfinite(p.pose.x_m) || !std::isfinite(p.pose.y_m) ||
          !std::isfinite(p.pose.theta_rad))
        std::abort();
      if (i > 0 && p.frame != poses[i - 1].frame + 1) std::abort();
    }
  } else if (err.rfind("poses.csv", 0) != 0) {
    std::abort();  // the message must name the file
  }
  return 0;
}
