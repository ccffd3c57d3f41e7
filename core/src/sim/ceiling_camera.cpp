#include "sightline/sim/ceiling_camera.hpp"

#include <cmath>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "sightline/sim/renderer.hpp"

namespace sightline::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kMarkHeight_m = 0.002;

cv::Mat1b colourMask(const cv::Mat3b& image, const cv::Vec3f& colour, int minExcess) {
  cv::Mat1b m(image.size(), uchar(0));
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image(y, x);
      int lo = 255, hi = 0;  // the weakest "on" channel against the strongest "off" one
      for (int c = 0; c < 3; ++c) {
        if (colour[c] > 0.5f)
          lo = std::min<int>(lo, p[c]);
        else
          hi = std::max<int>(hi, p[c]);
      }
      m(y, x) = lo - hi > minExcess ? 255 : 0;
    }
  return m;
}

// Algebraic (Kasa) circle fit; centre.
std::optional<Eigen::Vector2d> fitCircle(const std::vector<Eigen::Vector2d>& p) {
  if (p.size() < 5) return std::nullopt;
  Eigen::MatrixXd A(p.size(), 3);
  Eigen::VectorXd b(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    A(i, 0) = p[i].x(), A(i, 1) = p[i].y(), A(i, 2) = 1;
    b(i) = -(p[i].squaredNorm());
  }
  const Eigen::Vector3d s = A.colPivHouseholderQr().solve(b);
  if (!s.allFinite()) return std::nullopt;
  return Eigen::Vector2d(-0.5 * s(0), -0.5 * s(1));
}
}  // namespace

Eigen::Vector2d OverheadCamera::arenaFromWorld(const Eigen::Vector2d& w) const {
  const double c = std::cos(camera.mount.yaw_deg * kDeg), s = std::sin(camera.mount.yaw_deg * kDeg);
  return {w.x() * c + w.y() * s, leftWall_m - (-w.x() * s + w.y() * c)};
}

Eigen::Vector2d OverheadCamera::worldFromArena(const Eigen::Vector2d& a) const {
  const double c = std::cos(camera.mount.yaw_deg * kDeg), s = std::sin(camera.mount.yaw_deg * kDeg);
  const double f = a.x(), l = leftWall_m - a.y();
  return {f * c - l * s, f * s + l * c};
}

std::array<Eigen::Vector2d, 4> tileCornersWorld(const OverheadCamera& oc) {
  const double x0 = oc.tileX_m, x1 = oc.tileX_m + oc.tileLength_m, yl = oc.tileY_m, yr = oc.tileY_m + oc.tileWidth_m;
  return {oc.worldFromArena({x0, yl}), oc.worldFromArena({x1, yl}), oc.worldFromArena({x0, yr}),
          oc.worldFromArena({x1, yr})};
}

World overheadWorld(const World& world, const OverheadCamera& oc, const std::optional<Pose2D>& robot,
                    double robotRadius_m) {
  World w = world;
  for (const auto& c : tileCornersWorld(oc)) {
    Box pad;
    pad.centre = c;
    pad.sx_m = pad.sy_m = oc.padSize_m;
    pad.sz_m = kMarkHeight_m;
    pad.yaw_rad = oc.camera.mount.yaw_deg * kDeg;
    pad.colour = oc.padColour;
    w.boxes.push_back(pad);
  }
  if (robot) {
    Cylinder disc;
    disc.centre = {robot->x_m, robot->y_m};
    disc.radius_m = robotRadius_m;
    disc.height_m = kMarkHeight_m;
    disc.colour = oc.markerColour;
    w.cylinders.push_back(disc);
  }
  return w;
}

cv::Mat3b renderOverhead(const World& world, const OverheadCamera& oc, const std::optional<Pose2D>& robot,
                         double robotRadius_m, std::uint64_t noiseSeed) {
  const Renderer r(overheadWorld(world, oc, robot, robotRadius_m), oc.camera);
  cv::Mat3b img;
  r.renderImage(Pose2D{}, img, noiseSeed);  // the mount is in the world frame
  return img;
}

CeilingCalibration calibrateCeiling(const cv::Mat3b& image, const OverheadCamera& oc) {
  CeilingCalibration out;
  std::array<cv::Rect, 4> rois{};
  const auto corners = tileCornersWorld(oc);
  for (int i = 0; i < 4; ++i) {
    const auto px = oc.camera.projectRobot({corners[i].x(), corners[i].y(), 0.0});
    if (px) rois[i] = cv::Rect(static_cast<int>(px->x()) - 25, static_cast<int>(px->y()) - 25, 51, 51);
  }
  SpotFinderOptions opt;
  opt.colour = oc.padColour;
  out.search = findFourSpots(image, rois, opt);
  if (!out.search.spots) {
    out.error = "ceiling camera: " + out.search.error;
    return out;
  }
  FourSpots und;
  for (int i = 0; i < 4; ++i) und.px[i] = undistortToPixel(oc.camera, out.search.spots->px[i]);
  const MibdmSetup setup = MibdmSetup::fromCamera(oc.camera, 0.5 * oc.tileWidth_m, 0.0);
  out.mibdm = Mibdm::fromSpots(und, setup, out.error);
  if (!out.mibdm) out.error = "ceiling camera: " + out.error;
  out.frame.hx_m = oc.arenaFromWorld({oc.camera.mount.x_m, oc.camera.mount.y_m}).x();
  out.frame.leftLineY_m = oc.tileY_m;  // the surveyed tile; eq 10 would take it from the wall edge
  return out;
}

ArenaFix locateRobot(const cv::Mat3b& image, const CeilingCalibration& cal, const OverheadCamera& oc) {
  ArenaFix fix;
  if (!cal.mibdm) {
    fix.error = cal.error.empty() ? "ceiling camera not calibrated" : cal.error;
    return fix;
  }
  cv::Mat1b mask = colourMask(image, oc.markerColour, 60);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  int best = -1;
  for (size_t i = 0; i < contours.size(); ++i)
    if (best < 0 || contours[i].size() > contours[best].size()) best = static_cast<int>(i);
  if (best < 0 || contours[best].size() < 12) {
    fix.error = "robot marker not found in the overhead image";
    return fix;
  }
  fix.pixels = cv::countNonZero(mask);
  std::vector<Eigen::Vector2d> arena;
  double lowest = 0;
  for (const cv::Point& p : contours[best]) {
    const Eigen::Vector2d u = undistortToPixel(oc.camera, {p.x, p.y});
    lowest = std::max(lowest, u.y());
    if (cal.mibdm->nqp(u.y()) > 1) arena.push_back(ceilingArenaPoint(*cal.mibdm, cal.frame, u.x(), u.y()));
  }
  fix.arena = fitCircle(arena);
  if (!fix.arena) fix.error = "robot marker outline too small to fit";
  fix.inVisualDomain = cal.mibdm->inVisualDomain(lowest);
  return fix;
}

std::vector<Eigen::Vector2d> changedRegionFeet(const cv::Mat3b& image, const cv::Mat3b& empty, int minArea_px,
                                               const cv::Mat1b& exclude) {
  std::vector<Eigen::Vector2d> feet;
  if (image.empty() || image.size() != empty.size()) return feet;
  cv::Mat diff, grey, mask;
  cv::absdiff(image, empty, diff);
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  cv::threshold(grey, mask, 25, 255, cv::THRESH_BINARY);
  if (!exclude.empty()) mask.setTo(0, exclude);
  cv::Mat1i labels, stats;
  cv::Mat1d centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  for (int l = 1; l < n; ++l) {
    if (stats(l, cv::CC_STAT_AREA) < minArea_px) continue;
    const int bottom = stats(l, cv::CC_STAT_TOP) + stats(l, cv::CC_STAT_HEIGHT) - 1;
    int lo = image.cols, hi = -1;  // the bottom line: the region's columns on its lowest row
    for (int x = stats(l, cv::CC_STAT_LEFT); x < stats(l, cv::CC_STAT_LEFT) + stats(l, cv::CC_STAT_WIDTH); ++x)
      if (labels(bottom, x) == l) lo = std::min(lo, x), hi = std::max(hi, x);
    feet.emplace_back(0.5 * (lo + hi), bottom + 0.5);  // the lower edge of the lowest row
  }
  return feet;
}

std::vector<ArenaFix> locateObstacles(const cv::Mat3b& image, const cv::Mat3b& empty, const CeilingCalibration& cal,
                                      const OverheadCamera& oc, int minArea_px) {
  std::vector<ArenaFix> out;
  if (!cal.mibdm) return out;
  cv::Mat1b marker = colourMask(image, oc.markerColour, 60);
  cv::dilate(marker, marker, cv::Mat(), cv::Point(-1, -1), 2);
  for (const Eigen::Vector2d& foot : changedRegionFeet(image, empty, minArea_px, marker)) {
    ArenaFix f;
    const Eigen::Vector2d u = undistortToPixel(oc.camera, foot);
    if (cal.mibdm->nqp(u.y()) > 1) f.arena = ceilingArenaPoint(*cal.mibdm, cal.frame, u.x(), u.y());
    f.inVisualDomain = cal.mibdm->inVisualDomain(u.y());
    out.push_back(f);
  }
  return out;
}

}  // namespace sightline::sim
