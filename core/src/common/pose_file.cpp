#include "sightline/common/pose_file.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace sightline {
namespace {

const char* const kHeader = "frame,t_s,x_m,y_m,theta_rad";

// Five comma-separated finite numbers, the first an integer.
bool parseLine(const std::string& line, TimedPose& p) {
  double v[5];
  std::stringstream ss(line);
  std::string cell;
  int n = 0;
  while (std::getline(ss, cell, ',')) {
    if (n == 5 || cell.empty()) return false;
    char* end = nullptr;
    v[n] = std::strtod(cell.c_str(), &end);
    while (*end == ' ' || *end == '\r') ++end;
    if (*end != '\0' || !std::isfinite(v[n])) return false;
    ++n;
  }
  // The frame number must be a whole number that a long long holds exactly
  // (converting 1e300 would be undefined behaviour, not an error).
  if (n != 5 || v[0] != std::floor(v[0]) || std::fabs(v[0]) > 1e15) return false;
  p.frame = static_cast<long long>(v[0]);
  p.t_s = v[1];
  p.pose = Pose2D{v[2], v[3], v[4]};
  return true;
}

}  // namespace

std::string parsePoseFile(const std::string& text, const std::string& what, std::vector<TimedPose>& out) {
  out.clear();
  std::stringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line.rfind(kHeader, 0) != 0)
    return what + " line 1: expected the header '" + kHeader + "'";
  int lineNo = 1;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.empty() || line == "\r") continue;
    TimedPose p;
    if (!parseLine(line, p))
      return what + " line " + std::to_string(lineNo) + ": expected five numbers (" + kHeader + "), got '" + line + "'";
    if (!out.empty() && p.frame != out.back().frame + 1)
      return what + " line " + std::to_string(lineNo) + ": frame " + std::to_string(p.frame) +
             " does not follow frame " + std::to_string(out.back().frame);
    out.push_back(p);
  }
  if (out.empty()) return what + ": no poses after the header";
  return {};
}

std::string readPoseFile(const std::string& path, std::vector<TimedPose>& out) {
  std::ifstream in(path);
  if (!in) return "cannot open poses file '" + path + "'";
  std::stringstream ss;
  ss << in.rdbuf();
  return parsePoseFile(ss.str(), "poses file '" + path + "'", out);
}

}  // namespace sightline
