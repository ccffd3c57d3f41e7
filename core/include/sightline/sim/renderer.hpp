#pragma once
// Ray-casting renderer: the robot's camera view of the world (with the
// camera's distortion) plus per-pixel ground truth. Ground truth is for
// evaluation only — perception, mapping and control never read it.
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/sim/movers.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::sim {

struct RenderOutput {
  cv::Mat3b image;     // BGR
  cv::Mat1b label;     // 0 floor, 255 obstacle (anything not floor, incl. nothing hit)
  cv::Mat1f depth_m;   // z-depth along the optical axis, 0 where nothing is hit
  cv::Mat1w objectId;  // 0 floor / nothing, 1.. objects in world order (walls, boxes, cylinders, balls, movers)
};

class Renderer {
 public:
  Renderer(const World& world, const CameraModel& camera);
  ~Renderer();
  // `robotPose` is the true pose; `noiseSeed` selects the sensor-noise sample;
  // `movers` the moving obstacles' poses (MovingObstacles::poses(); empty = their
  // starting poses). Thread-safe: render() only reads the renderer.
  void render(const Pose2D& robotPose, RenderOutput& out, std::uint64_t noiseSeed = 0,
              const std::vector<MoverPose>& movers = {}) const;
  // The same image as render() (bit for bit) without the ground truth, for the
  // closed loop, which needs only the camera's view.
  void renderImage(const Pose2D& robotPose, cv::Mat3b& image, std::uint64_t noiseSeed = 0,
                   const std::vector<MoverPose>& movers = {}) const;

  // The image in two steps, for a camera standing still: renderRadiance() gives
  // each channel's noise-free value (colour x vignetting x 255, before sensor
  // noise and rounding), expose() the image from it with the noise of
  // `noiseSeed` — together the very pixels renderImage() gives, and expose()
  // costs a small fraction of a render.
  void renderRadiance(const Pose2D& robotPose, cv::Mat3f& radiance, const std::vector<MoverPose>& movers = {}) const;
  void expose(const cv::Mat3f& radiance, cv::Mat3b& image, std::uint64_t noiseSeed) const;
  // For tests: shade every pixel with the per-pixel reference path instead of
  // the floor's four-pixel path (the same image, bit for bit, only slower).
  void setScalarReference(bool on);

  struct Impl;  // render_internal.hpp (public for its helper functions only)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::sim
