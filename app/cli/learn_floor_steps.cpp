// Steps of `sightline-cli learn-floor`: the floor images and the floor region.
#include "learn_floor_steps.hpp"

#include <algorithm>

#include <opencv2/core.hpp>

#include "cli_util.hpp"
#include "sightline/geometry/floor_mask.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/pipeline/pipeline.hpp"

namespace sightline::cli::learn_floor {

std::string sizeText(const cv::Size& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

std::string readImages(FrameSource& src, int maxImages, std::vector<cv::Mat>& images, long long& skipped) {
  const long long total = src.frameCount();
  const long long step = total > maxImages ? (total + maxImages - 1) / maxImages : 1;
  std::string firstName;
  FrameLoop loop;
  const std::string err = loop.run("learn-floor", src, [&](Frame& frame) -> std::string {
    if (loop.frames % step != 0 || static_cast<long long>(images.size()) >= maxImages) return {};
    if (frame.image.type() != CV_8UC3) {
      warn("learn-floor", "'" + frame.name + "' is not a colour image (skipped)");
      ++loop.skipped;
      return {};
    }
    if (!images.empty() && frame.image.size() != images.front().size())
      return "image '" + frame.name + "' is " + sizeText(frame.image.size()) + " but the first image ('" + firstName +
             "') is " + sizeText(images.front().size()) + ": all floor images must have one size";
    if (images.empty()) firstName = frame.name;
    images.push_back(frame.image.clone());
    return {};
  });
  skipped = loop.skipped;
  return err;
}

std::string floorRegion(const Args& a, const cv::Size& size, const std::optional<CameraModel>& camera,
                        cv::Mat1b& region) {
  if (a.region == "all" && !camera) return {};
  ParamValues p(&builtinParamTable());
  std::string e = p.set("colour.region", a.region == "trapezoid" ? 1 : 0);
  if (e.empty()) e = p.set("colour.band_fraction", std::min(a.fraction, 0.6));
  if (!e.empty()) return e;
  const cv::Mat1b visible = camera ? floorVisibleMask(AnalyticGroundModel(*camera)) : cv::Mat1b();
  if (a.region == "all") {
    region = visible;
  } else {
    region = ColourDetector::safeRegion(size, p, camera ? &static_cast<const cv::Mat&>(visible) : nullptr);
    if (a.fraction > 0.6) {  // beyond the parameter's range: a taller band drawn here
      region.setTo(0);
      region.rowRange(size.height - static_cast<int>(a.fraction * size.height), size.height).setTo(255);
      if (camera) cv::bitwise_and(region, visible, region);
    }
  }
  if (cv::countNonZero(region) == 0) return "the floor region is empty (does the camera see the floor in this region?)";
  return {};
}

}  // namespace sightline::cli::learn_floor
