#pragma once
// A running simulated world: robot physics plus rendering from its camera.
// Thread-safe: physics, rendering and link servers may run on different threads.
#include <memory>
#include <mutex>

#include "sightline/sim/renderer.hpp"
#include "sightline/sim/sim_robot.hpp"

namespace sightline::sim {

class Simulation {
 public:
  explicit Simulation(Scenario scenario, std::uint64_t seed = 1);
  const Scenario& scenario() const { return scenario_; }
  const CameraModel& camera() const { return scenario_.camera; }

  void setCommand(const Twist& cmd);
  void step(double dt_s);
  // Renders the view from the current true pose. The returned frame carries the
  // odometry pose (what a real robot would report), never the true pose.
  Frame renderFrame(RenderOutput* groundTruth = nullptr);

  Pose2D truePose() const;
  Odometry odometry() const;  // noisy odometry pose, measured velocity, sim time
  int collisions() const;       // contact onsets (static or moving obstacles)
  bool inCollision() const;     // the last physics substep was blocked: pushing against something
  bool inContact() const;       // touching an obstacle since a collision
  double contactTime_s() const; // total time in contact
  BumpState bumpState() const;  // what the bumpers and motor stall sensing report now
  std::vector<MoverPose> moverPoses() const;
  double time_s() const;
  void resetOdometry();

 private:
  Scenario scenario_;
  mutable std::mutex m_;
  SimRobot robot_;
  Renderer renderer_;
  std::uint64_t frameSeq_ = 0;
  std::uint64_t seed_ = 1;  // selects the sensor-noise sequence of the frames
  // The last image-only frame's pose, and its noise-free image once the camera stood still.
  void renderStill(const Pose2D& pose, const std::vector<MoverPose>& movers, std::uint64_t noiseSeed, cv::Mat3b& image);
  std::mutex stillM_;
  bool stillValid_ = false;
  Pose2D stillPose_;
  std::vector<MoverPose> stillMovers_;
  cv::Mat3f radiance_;
};

}  // namespace sightline::sim
