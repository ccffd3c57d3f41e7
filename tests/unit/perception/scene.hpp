#pragma once
// Synthetic frames whose answer is known: a uniform (slightly noisy) floor and
// coloured blocks drawn with cv::rectangle.
#include <optional>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/common/params.hpp"
#include "sightline/geometry/ground_model.hpp"
#include "sightline/perception/detector.hpp"
#include "sightline/perception/segmenter.hpp"

namespace sightline::test {

inline CameraModel testCamera(int w = 320, int h = 240, double pitch_deg = 30.0) {
  Mount m;
  m.height_m = 0.2;
  m.pitch_deg = pitch_deg;
  return CameraModel::withFov(w, h, 60.0, m);
}

inline cv::Mat floorImage(int w = 320, int h = 240, cv::Scalar bgr = {110, 120, 130}, double noise = 2.0,
                          int seed = 1) {
  cv::Mat img(h, w, CV_8UC3, bgr);
  if (noise > 0) {
    cv::Mat n(h, w, CV_16SC3);
    cv::RNG rng(seed);
    rng.fill(n, cv::RNG::NORMAL, 0, noise);
    cv::Mat s;
    img.convertTo(s, CV_16SC3);
    s += n;
    s.convertTo(img, CV_8UC3);
  }
  return img;
}

struct PerceptionParams {
  ParamTable table{perceptionParams()};
  ParamValues values{&table};
  void set(const std::string& k, double v) {
    const std::string e = values.set(k, v);
    if (!e.empty()) throw std::runtime_error(e);
  }
};

// A detector on frames as the segmenter calls it: grey image, ground model and
// its floor-visible mask, the perception parameters, optionally the previous frame.
struct DetectorHarness {
  PerceptionParams p;
  AnalyticGroundModel ground;
  cv::Mat1b gray, prevGray, floorVisible;
  Frame frame, prev;
  explicit DetectorHarness(const CameraModel& cam = testCamera()) : ground(cam) {
    floorVisible.create(ground.height(), ground.width());
    for (int v = 0; v < ground.height(); ++v)
      for (int u = 0; u < ground.width(); ++u) floorVisible(v, u) = ground.seesFloor(u, v) ? 255 : 0;
  }
  // `pose`: the frame's odometry (detectors that follow the robot's motion).
  Evidence run(Detector& d, const cv::Mat& img, bool withPrevious = false, std::optional<Pose2D> pose = std::nullopt) {
    frame.image = img;
    cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
    DetectorInput in;
    in.frame = &frame;
    in.gray = &gray;
    in.previous = withPrevious ? &prev : nullptr;
    in.previousGray = withPrevious ? &prevGray : nullptr;
    in.ground = &ground;
    in.floorVisible = &floorVisible;
    in.params = &p.values;
    in.odomPose = pose;
    Evidence e;
    d.detect(in, e);
    prev.image = img;
    prevGray = gray.clone();
    return e;
  }
};

// The share of r that the evidence calls obstacle (>= 0.5).
inline double obstacleFraction(const cv::Mat1f& e, const cv::Rect& r) {
  return static_cast<double>(cv::countNonZero(e(r) >= 0.5f)) / r.area();
}

}  // namespace sightline::test
