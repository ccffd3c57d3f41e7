#include "sightline/sim/simulation.hpp"

#include "sightline/sim/laser_rig.hpp"

namespace sightline::sim {

Simulation::Simulation(Scenario scenario, std::uint64_t seed)
    : scenario_(std::move(scenario)),
      robot_(scenario_.world, scenario_.robot, scenario_.start, seed),
      renderer_(scenario_.world, scenario_.camera),
      seed_(seed) {}

void Simulation::setCommand(const Twist& cmd) {
  std::lock_guard<std::mutex> lock(m_);
  robot_.setCommand(cmd);
}

void Simulation::step(double dt_s) {
  std::lock_guard<std::mutex> lock(m_);
  robot_.step(dt_s);
}

Frame Simulation::renderFrame(RenderOutput* groundTruth) {
  Pose2D pose, odom;
  std::vector<MoverPose> movers;
  double t = 0;
  std::uint64_t seq = 0;
  {
    std::lock_guard<std::mutex> lock(m_);
    pose = robot_.truePose();
    odom = robot_.odomPose();
    t = robot_.time_s();
    seq = frameSeq_++;
    movers = robot_.movers().poses();
  }
  // Rendering reads only immutable state, so it runs outside the lock and
  // physics keeps stepping meanwhile.
  Frame f;
  if (groundTruth) {
    renderer_.render(pose, *groundTruth, seed_ * 1000003ull + seq, movers);
    drawLaserSpots(groundTruth->image, scenario_.world, scenario_.camera, scenario_.laserRig, pose, movers);
    f.image = groundTruth->image.clone();
  } else {
    cv::Mat3b image;  // the same pixels as with ground truth, less work
    renderStill(pose, movers, seed_ * 1000003ull + seq, image);
    drawLaserSpots(image, scenario_.world, scenario_.camera, scenario_.laserRig, pose, movers);  // seed 001 rig
    f.image = image;
  }
  f.t_s = t;
  f.seq = seq;
  f.odomPose = odom;
  return f;
}

namespace {
bool samePoses(const std::vector<MoverPose>& a, const std::vector<MoverPose>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].centre != b[i].centre || a[i].heading_rad != b[i].heading_rad || a[i].gait_rad != b[i].gait_rad)
      return false;
  return true;
}
}  // namespace

// A camera that has not moved since the last frame (and no mover either) sees
// the same noise-free image: it is rendered once and only the sensor noise is
// redone per frame (Renderer::expose, the same pixels as renderImage).
void Simulation::renderStill(const Pose2D& pose, const std::vector<MoverPose>& movers, std::uint64_t noiseSeed,
                             cv::Mat3b& image) {
  std::lock_guard<std::mutex> lock(stillM_);
  const bool still = stillValid_ && pose == stillPose_ && samePoses(movers, stillMovers_);
  stillPose_ = pose, stillMovers_ = movers, stillValid_ = true;
  if (!still) {
    radiance_.release();
    renderer_.renderImage(pose, image, noiseSeed, movers);
    return;
  }
  if (radiance_.empty()) renderer_.renderRadiance(pose, radiance_, movers);
  renderer_.expose(radiance_, image, noiseSeed);
}

Pose2D Simulation::truePose() const {
  std::lock_guard<std::mutex> lock(m_);
  return robot_.truePose();
}

Odometry Simulation::odometry() const {
  std::lock_guard<std::mutex> lock(m_);
  return {robot_.time_s(), robot_.odomPose(), robot_.velocity()};
}

int Simulation::collisions() const {
  std::lock_guard<std::mutex> lock(m_);
  return robot_.collisions();
}

bool Simulation::inCollision() const {
  std::lock_guard<std::mutex> lock(m_);
  return robot_.inCollision();
}

bool Simulation::inContact() const {
  std::lock_guard<std::mutex> lock(m_);
  return robot_.inContact();
}

double Simulation::contactTime_s() const {
  std::lock_guard<std::mutex> lock(m_);
  return robot_.contactTime_s();
}

BumpState Simulation::bumpState() const {
  std::lock_guard<std::mutex> lock(m_);
  return robot_.bumpState();
}

std::vector<MoverPose> Simulation::moverPoses() const {
  std::lock_guard<std::mutex> lock(m_);
  return robot_.movers().poses();
}

double Simulation::time_s() const {
  std::lock_guard<std::mutex> lock(m_);
  return robot_.time_s();
}

void Simulation::resetOdometry() {
  std::lock_guard<std::mutex> lock(m_);
  robot_.resetOdometry();
}

}  // namespace sightline::sim
