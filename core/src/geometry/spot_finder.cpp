// The four-spot rig's geometry and the spot finder (seed 001 sec. IV-2 step 1:
// "the robot locates the red spots in the pre-set regions of interest").
#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "sightline/geometry/four_spot.hpp"

namespace sightline {

namespace {
constexpr double kDeg = M_PI / 180.0;
const char* const kSpotNames[4] = {"Ls1 (left near)", "Ls2 (left far)", "Ls3 (right near)", "Ls4 (right far)"};
// Per pixel of `r`: the weakest "on" channel minus the strongest "off" one,
// and the mask of pixels above `minExcess`; returns the count of saturated pixels.
int excessMap(const cv::Mat3b& image, const cv::Rect& r, const std::vector<int>& on, const std::vector<int>& off,
              int minExcess, cv::Mat1i& excess, cv::Mat1b& mask) {
  excess.create(r.height, r.width);
  mask.create(r.height, r.width);
  int saturated = 0;
  for (int y = 0; y < r.height; ++y) {
    const cv::Vec3b* px = image.ptr<cv::Vec3b>(r.y + y) + r.x;
    for (int x = 0; x < r.width; ++x) {
      int lo = 255, hi = 0;
      for (int c : on) lo = std::min<int>(lo, px[x][c]);
      for (int c : off) hi = std::max<int>(hi, px[x][c]);
      excess(y, x) = lo - hi;
      mask(y, x) = lo - hi > minExcess ? 255 : 0;
      saturated += (px[x][0] >= 250 && px[x][1] >= 250 && px[x][2] >= 250);
    }
  }
  return saturated;
}
}  // namespace

Eigen::Vector3d LaserRig::origin(int i) const {
  const double side = i < 2 ? 1.0 : -1.0;
  const double z = (i % 2 == 0) ? zLow_m : zHigh_m;
  return {x_m, y_m + side * 0.5 * spacing_m, z};
}

Eigen::Vector3d LaserRig::direction() const {
  const double p = pitch_deg * kDeg, y = yaw_deg * kDeg;
  return {std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), -std::sin(p)};
}

std::optional<Eigen::Vector3d> LaserRig::floorSpot(int i) const {
  const Eigen::Vector3d d = direction(), o = origin(i);
  if (!(d.z() < -1e-6) || !(o.z() > 0)) return std::nullopt;
  return Eigen::Vector3d(o - d * (o.z() / d.z()));
}

std::string LaserRig::validate() const {
  if (!(spacing_m > 0)) return "laser_rig.spacing_m must be positive";
  if (!(zLow_m > 0 && zHigh_m > zLow_m)) return "laser_rig: need 0 < z_low_m < z_high_m";
  if (!(pitch_deg > 0 && pitch_deg < 90)) return "laser_rig.pitch_deg must be in (0, 90): the beams must meet the floor";
  if (!(spotRadius_m > 0)) return "laser_rig.spot_radius_m must be positive";
  if (!(gain > 0)) return "laser_rig.gain must be positive";
  return "";
}

SpotResult findSpot(const cv::Mat3b& image, const cv::Rect& roi, const SpotFinderOptions& opt) {
  SpotResult res;
  if (image.empty()) {
    res.error = "empty image";
    return res;
  }
  const cv::Rect r = roi & cv::Rect(0, 0, image.cols, image.rows);
  if (r.area() <= 0) {
    res.error = "region of interest outside the image";
    return res;
  }
  std::vector<int> on, off;
  for (int c = 0; c < 3; ++c) (opt.colour[c] > 0.5f ? on : off).push_back(c);
  if (on.empty() || off.empty()) {
    res.error = "spot colour must have channels on and off (a hue, not grey)";
    return res;
  }
  cv::Mat1i excess;
  cv::Mat1b mask;
  const int saturated = excessMap(image, r, on, off, opt.minExcess, excess, mask);
  cv::Mat1i labels, stats;
  cv::Mat1d centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<double> w(n, 0), sx(n, 0), sy(n, 0);
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      const int l = labels(y, x);
      if (l == 0) continue;
      const double e = excess(y, x) - opt.minExcess;
      w[l] += e;
      sx[l] += e * x;
      sy[l] += e * y;
    }
  int best = -1, tooBig = 0;
  double second = 0;
  for (int l = 1; l < n; ++l) {
    const int area = stats(l, cv::CC_STAT_AREA);
    if (area < opt.minArea_px) continue;
    if (area > opt.maxArea_px) {
      ++tooBig;
      continue;
    }
    ++res.blobs;
    if (best < 0 || w[l] > w[best]) {
      if (best >= 0) second = std::max(second, w[best]);
      best = l;
    } else {
      second = std::max(second, w[l]);
    }
  }
  if (best < 0) {
    std::ostringstream m;
    if (saturated * 2 > r.area())
      m << "region saturated (" << 100 * saturated / r.area() << " % of its pixels at full scale): no spot can be told from the scene";
    else if (tooBig)
      m << "no spot: " << tooBig << " coloured region(s) larger than " << opt.maxArea_px << " px";
    else
      m << "no spot of the laser's colour in the region (needs " << opt.minExcess << " grey levels above the other channels)";
    res.error = m.str();
    return res;
  }
  if (second >= opt.ambiguity * w[best]) {
    res.error = "ambiguous: " + std::to_string(res.blobs) + " bright spots of similar strength in the region";
    return res;
  }
  res.weight = w[best];
  res.area_px = stats(best, cv::CC_STAT_AREA);
  res.centre = Eigen::Vector2d(r.x + sx[best] / w[best], r.y + sy[best] / w[best]);
  return res;
}

FourSpotSearch findFourSpots(const cv::Mat3b& image, const std::array<cv::Rect, 4>& rois, const SpotFinderOptions& opt) {
  FourSpotSearch out;
  FourSpots s;
  std::string err;
  for (int i = 0; i < 4; ++i) {
    out.each[i] = findSpot(image, rois[i], opt);
    if (out.each[i].centre)
      s.px[i] = *out.each[i].centre;
    else
      err += std::string(err.empty() ? "" : "; ") + kSpotNames[i] + ": " + out.each[i].error;
  }
  for (int i = 0; i < 4 && err.empty(); ++i)
    for (int j = i + 1; j < 4; ++j)
      if ((s.px[i] - s.px[j]).norm() < 2.0) {
        err = std::string(kSpotNames[i]) + " and " + kSpotNames[j] + " are the same spot (overlapping regions)";
        break;
      }
  if (!err.empty()) {
    int found = 0;
    for (const auto& e : out.each) found += e.centre ? 1 : 0;
    out.error = "four-spot: found " + std::to_string(found) + " of 4 spots: " + err;
    return out;
  }
  out.spots = s;
  return out;
}

std::array<cv::Rect, 4> rigRois(const CameraModel& cam, const LaserRig& rig, int half_px) {
  std::array<cv::Rect, 4> rois{};
  const cv::Rect img(0, 0, cam.width, cam.height);
  for (int i = 0; i < 4; ++i) {
    const auto p = rig.floorSpot(i);
    if (!p) continue;
    const auto px = cam.projectRobot(*p);
    if (!px || px->x() < 0 || px->y() < 0 || px->x() >= cam.width || px->y() >= cam.height) continue;
    const int u = static_cast<int>(std::lround(px->x())), v = static_cast<int>(std::lround(px->y()));
    rois[i] = cv::Rect(u - half_px, v - half_px, 2 * half_px + 1, 2 * half_px + 1) & img;
  }
  return rois;
}

}  // namespace sightline
