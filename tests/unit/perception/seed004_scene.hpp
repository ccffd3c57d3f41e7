#pragma once
// Rendered moving sequences for the seed 004 tests: the simulator's exact
// poses and ground truth, with odometry noise added here.
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <random>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/common/params.hpp"
#include "sightline/geometry/ground_model.hpp"
#include "sightline/perception/features/ipt_detector.hpp"
#include "sightline/sim/renderer.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::test004 {

struct SeqFrame {
  sim::RenderOutput render;
  Pose2D truePose, odomPose;
};

// Straight drive from `start` along its heading in steps of step_m; odometry accumulates
// Gaussian noise per step (sigma_m on each axis, sigma_rad on heading).
// `paint` may alter each rendered image (e.g. a painted shadow) before use.
inline std::vector<SeqFrame> renderDrive(const sim::World& world, const CameraModel& cam, int frames,
                                         double step_m, double sigma_m, double sigma_rad, unsigned seed = 7,
                                         const std::function<void(SeqFrame&)>& paint = {}, Pose2D start = {}) {
  sim::Renderer r(world, cam);
  std::mt19937 rng(seed);
  std::normal_distribution<double> nm(0, sigma_m > 0 ? sigma_m : 1e-12), na(0, sigma_rad > 0 ? sigma_rad : 1e-12);
  std::vector<SeqFrame> out(frames);
  Pose2D odom;
  for (int i = 0; i < frames; ++i) {
    out[i].truePose = {start.x_m + i * step_m * std::cos(start.theta_rad),
                       start.y_m + i * step_m * std::sin(start.theta_rad), start.theta_rad};
    if (i == 0) odom = start;
    if (i > 0) {
      // Noise on the body-frame increment, integrated like wheel odometry.
      const double dx = step_m + nm(rng), dy = nm(rng);
      odom.x_m += dx * std::cos(odom.theta_rad) - dy * std::sin(odom.theta_rad);
      odom.y_m += dx * std::sin(odom.theta_rad) + dy * std::cos(odom.theta_rad);
      odom.theta_rad += na(rng);
    }
    out[i].odomPose = odom;
    r.render(out[i].truePose, out[i].render, static_cast<std::uint64_t>(i + 1));
    if (paint) paint(out[i]);
  }
  return out;
}

// Runs the "ipt" detector over the sequence and returns the last frame's evidence.
struct DetectorRun {
  ParamTable table{features::IptDetector::params()};
  ParamValues values{&table};
  features::IptDetector det;
  Evidence ev;

  void run(const std::vector<SeqFrame>& seq, const CameraModel& cam, int upTo = -1) {
    AnalyticGroundModel ground(cam);
    if (const char* e = std::getenv("SEED004_SET")) {  // debugging aid: "k=v;k=v"
      std::string all(e);
      for (size_t a = 0; a < all.size();) {
        const size_t b = std::min(all.find(';', a), all.size());
        values.applyAssignment(all.substr(a, b - a));
        a = b + 1;
      }
    }
    const int n = upTo < 0 ? static_cast<int>(seq.size()) : upTo;
    for (int i = 0; i < n; ++i) {
      Frame f;
      f.image = seq[i].render.image;
      f.odomPose = seq[i].odomPose;
      f.seq = static_cast<std::uint64_t>(i);
      cv::Mat gray;
      cv::cvtColor(f.image, gray, cv::COLOR_BGR2GRAY);
      DetectorInput in;
      in.frame = &f;
      in.gray = &gray;
      in.ground = &ground;
      in.params = &values;
      det.detect(in, ev);
    }
  }
};

// Debugging aid: with SEED004_DEBUG_DIR set, writes the frame with its
// features (blue floor, red obstacle, magenta above horizon, grey rejected /
// far), contact traces (yellow) and the edge map.
inline void dumpDebug(const std::string& name, const cv::Mat& bgr, const features::IptFeatureChain& c) {
  const char* dir = std::getenv("SEED004_DEBUG_DIR");
  if (!dir) return;
  cv::Mat img = bgr.clone();
  if (!c.edges().empty()) img.setTo(cv::Scalar(0, 160, 0), c.edges());
  for (const auto& ct : c.contacts()) {
    cv::line(img, ct.featurePx, ct.contactPx, {0, 255, 255}, 1);
    cv::circle(img, ct.contactPx, 3, {0, 255, 255}, -1);
  }
  for (const auto& f : c.features()) {
    using FC = features::FeatureClass;
    const cv::Scalar col = f.cls == FC::Floor ? cv::Scalar(255, 0, 0) : f.cls == FC::Obstacle ? cv::Scalar(0, 0, 255)
                           : f.cls == FC::Above  ? cv::Scalar(255, 0, 255) : cv::Scalar(128, 128, 128);
    cv::circle(img, f.curPx, 3, col, 1);
  }
  cv::imwrite(std::string(dir) + "/" + name + ".png", img);
}

// Ground truth of a feature at pixel p: +1 obstacle, 0 floor, -1 mixed (its
// 5x5 neighbourhood has both labels) or outside.
inline int truthAt(const sim::RenderOutput& r, cv::Point2f p) {
  const int u = cvRound(p.x), v = cvRound(p.y);
  if (u < 2 || v < 2 || u >= r.label.cols - 2 || v >= r.label.rows - 2) return -1;
  int ob = 0;
  for (int dv = -2; dv <= 2; ++dv)
    for (int du = -2; du <= 2; ++du) ob += r.label(v + dv, u + du) != 0;
  return ob == 25 ? 1 : ob == 0 ? 0 : -1;
}

// Height above the floor of the scene point seen at pixel p (from the depth).
inline double heightAt(const sim::RenderOutput& r, const CameraModel& cam, cv::Point2f p) {
  const int u = cvRound(p.x), v = cvRound(p.y);
  const double z = r.depth_m(v, u);
  if (z <= 0) return 1e9;  // nothing hit: sky
  const Eigen::Vector2d xn = cam.undistortPixel({p.x, p.y});
  const Eigen::Vector3d pc(xn.x() * z, xn.y() * z, z);
  return (cam.robotFromCamera() * pc + cam.positionInRobot()).z();
}

}  // namespace sightline::test004
