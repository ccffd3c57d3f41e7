#include "sightline/calib/mount.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>

namespace sightline::calib {
namespace {
constexpr double kDeg = M_PI / 180.0;
}

std::vector<cv::Point3f> boardCornersOnFloor(const BoardSpec& board, const BoardPlacement& place, int labelling) {
  const double sa = (labelling & 1) ? -1 : 1, sb = (labelling & 2) ? -1 : 1;
  const double c = std::cos(place.yaw_deg * kDeg), s = std::sin(place.yaw_deg * kDeg);
  const bool colsLong = board.cols >= board.rows;
  std::vector<cv::Point3f> out;
  out.reserve(static_cast<size_t>(board.cols) * board.rows);
  for (int j = 0; j < board.rows; ++j)
    for (int i = 0; i < board.cols; ++i) {
      // Board-centred coordinates along the corner rows (a) and columns (b).
      const double a = (i - (board.cols - 1) / 2.0) * board.square_m * sa;
      const double b = (j - (board.rows - 1) / 2.0) * board.square_m * sb;
      // Yaw 0: the long side along robot y, the short along robot x.
      const double lx = colsLong ? b : a, ly = colsLong ? a : b;
      out.emplace_back(static_cast<float>(place.centre_x_m + c * lx - s * ly),
                       static_cast<float>(place.centre_y_m + s * lx + c * ly), 0.f);
    }
  return out;
}

Mount mountFromPose(const cv::Matx33d& R_rc, const cv::Vec3d& p) {
  // CameraModel::robotFromCamera() = Rz(yaw) Ry(pitch) Rx(roll) * base.
  const cv::Matx33d base(0, 0, 1, -1, 0, 0, 0, -1, 0);
  const cv::Matx33d M = R_rc * base.t();
  Mount m;
  m.yaw_deg = std::atan2(M(1, 0), M(0, 0)) / kDeg;
  m.pitch_deg = -std::asin(std::clamp(M(2, 0), -1.0, 1.0)) / kDeg;
  m.roll_deg = std::atan2(M(2, 1), M(2, 2)) / kDeg;
  m.x_m = p[0];
  m.y_m = p[1];
  m.height_m = p[2];
  return m;
}

namespace {
struct Candidate {
  cv::Matx33d R_rc;
  cv::Vec3d position;
  double rms_px = std::numeric_limits<double>::infinity();
};

Candidate solveLabelling(const CameraModel& cam, const std::vector<cv::Point3f>& floorPts,
                         const std::vector<std::vector<cv::Point2f>>& views) {
  std::vector<cv::Point3f> obj;
  std::vector<cv::Point2f> img;
  for (const auto& v : views) {
    obj.insert(obj.end(), floorPts.begin(), floorPts.end());
    img.insert(img.end(), v.begin(), v.end());
  }
  const cv::Matx33d K(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  const cv::Mat D(cam.dist.size(), 1, CV_64F, const_cast<double*>(cam.dist.data()));
  cv::Mat rvec, tvec;
  Candidate c;
  if (!cv::solvePnP(obj, img, K, D, rvec, tvec, false, cv::SOLVEPNP_IPPE)) return c;
  cv::solvePnPRefineLM(obj, img, K, D, rvec, tvec,
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-12));
  std::vector<cv::Point2f> proj;
  cv::projectPoints(obj, rvec, tvec, K, D, proj);
  double sq = 0;
  for (size_t i = 0; i < img.size(); ++i) sq += std::pow(cv::norm(proj[i] - img[i]), 2);
  cv::Matx33d R_cr;
  cv::Rodrigues(rvec, R_cr);
  c.R_rc = R_cr.t();
  c.position = -(c.R_rc * cv::Vec3d(tvec));
  c.rms_px = std::sqrt(sq / img.size());
  return c;
}
}  // namespace

bool calibrateMount(const CameraModel& camera, const BoardSpec& board, const BoardPlacement& place,
                    const std::vector<std::vector<cv::Point2f>>& views, MountResult& out, std::string& error) {
  if (views.empty()) {
    error = "no view of the board to measure the mount from";
    return false;
  }
  if (board.cols == board.rows) {
    error = "a square pattern (" + std::to_string(board.cols) + "x" + std::to_string(board.rows) +
            ") has no long side to place it by; use a board with COLS != ROWS";
    return false;
  }
  Candidate best;
  double bestRms = std::numeric_limits<double>::infinity();
  std::vector<Candidate> above;
  for (int l = 0; l < 4; ++l) {
    const Candidate c = solveLabelling(camera, boardCornersOnFloor(board, place, l), views);
    if (!std::isfinite(c.rms_px) || c.position[2] <= 0) continue;  // camera under the floor: a mirrored labelling
    above.push_back(c);
    bestRms = std::min(bestRms, c.rms_px);
  }
  double bestDist = std::numeric_limits<double>::infinity();
  for (const auto& c : above) {
    if (c.rms_px > 2 * bestRms + 0.5) continue;  // a labelling that does not fit
    const double d = std::hypot(c.position[0], c.position[1]);
    if (d < bestDist) {
      bestDist = d;
      best = c;
    }
  }
  if (!std::isfinite(bestDist)) {
    error = "no camera pose above the floor fits the board's corners (is --camera this camera's file?)";
    return false;
  }
  out.mount = mountFromPose(best.R_rc, best.position);
  out.rms_px = best.rms_px;
  out.views = static_cast<int>(views.size());
  return true;
}

}  // namespace sightline::calib
