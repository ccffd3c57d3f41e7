#include "sightline/sim/sim_frame_source.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

namespace sightline::sim {
namespace {

class SimulatorSource final : public FrameSource {
 public:
  SimulatorSource(std::shared_ptr<Simulation> s, double fps, bool step)
      : sim_(std::move(s)), period_(1.0 / std::max(1.0, fps)), step_(step) {}
  std::optional<Frame> next(std::string&) override {
    const double now = monotonicSeconds();
    if (nextAt_ == 0) nextAt_ = now;
    if (nextAt_ > now) std::this_thread::sleep_for(std::chrono::duration<double>(nextAt_ - now));
    if (step_) {
      const double t = monotonicSeconds();
      double dt = lastStep_ == 0 ? 0 : std::min(t - lastStep_, 0.25);
      lastStep_ = t;
      while (dt > 1e-6) {  // sub-steps keep collisions honest at low frame rates
        const double h = std::min(dt, 0.01);
        sim_->step(h);
        dt -= h;
      }
    }
    nextAt_ = std::max(nextAt_ + period_, monotonicSeconds() - period_);
    Frame f = sim_->renderFrame();
    f.t_s = monotonicSeconds();  // one clock for every live source
    return f;
  }
  bool finished() const override { return false; }
  std::string description() const override { return "simulator: " + sim_->scenario().name; }
  bool isLive() const override { return true; }
  std::optional<CameraModel> camera() const override { return sim_->camera(); }

 private:
  std::shared_ptr<Simulation> sim_;
  double period_;
  bool step_;
  double nextAt_ = 0, lastStep_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> openSimulatorSource(std::shared_ptr<Simulation> sim, double fps, bool stepPhysics) {
  return std::make_unique<SimulatorSource>(std::move(sim), fps, stepPhysics);
}

std::unique_ptr<FrameSource> openSimulatorSpec(const std::string& spec, std::string& error) {
  if (spec.rfind("sim:", 0) != 0) {
    error = "'" + spec + "' is not a simulator source (expected sim:NAME)";
    return nullptr;
  }
  auto sc = loadScenario(spec.substr(4), error);
  if (!sc) return nullptr;
  return openSimulatorSource(std::make_shared<Simulation>(*sc), 30.0, true);
}

}  // namespace sightline::sim
