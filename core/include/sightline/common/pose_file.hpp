#pragma once
// Pose files as `sightline-cli render` writes them (poses.csv):
//   frame,t_s,x_m,y_m,theta_rad
// one line per frame, frames numbered consecutively.
#include <string>
#include <vector>

#include "sightline/common/types.hpp"

namespace sightline {

struct TimedPose {
  long long frame = 0;
  double t_s = 0;
  Pose2D pose;
};

// Reads the whole file into `out`; "" or a message naming the file and line.
std::string readPoseFile(const std::string& path, std::vector<TimedPose>& out);
// Parses the text of such a file (`what` names it in messages).
std::string parsePoseFile(const std::string& text, const std::string& what, std::vector<TimedPose>& out);

}  // namespace sightline
