#include "sightline/eval/closed_loop_run.hpp"

#include <chrono>

#include "sightline/common/params.hpp"
#include "sightline/sim/movers.hpp"
#include "sightline/sim/simulation.hpp"

namespace sightline::eval {
namespace {

// The camera sees a robot-frame point: it projects inside the image.
bool inCameraView(const CameraModel& cam, double x_m, double y_m, double z_m) {
  const auto p = cam.projectRobot({x_m, y_m, z_m});
  return p && p->x() >= 0 && p->y() >= 0 && p->x() < cam.width && p->y() < cam.height;
}

// The latest map holds an obstacle within one cell or so of the point.
bool mapHolds(const FrameResultPtr& r, double x_m, double y_m) {
  if (!r) return false;
  const OccupancyGrid& g = r->grid;
  const double d = std::max(0.04, g.resolution_m());
  for (double dx : {-d, 0.0, d})
    for (double dy : {-d, 0.0, d})
      if (g.at(x_m + dx, y_m + dy) == OccupancyGrid::Occupied) return true;
  return false;
}

}  // namespace

std::string ClosedLoopRun::write(const std::string& dir) const {
  if (!recorder) return "no run to write";
  if (auto e = recorder->writeSummaryJson(dir + "/summary.json", wall_s); !e.empty()) return e;
  if (auto e = recorder->writeTrajectoryCsv(dir + "/trajectory.csv"); !e.empty()) return e;
  return recorder->writeTrajectoryPng(dir + "/trajectory.png");
}

ClosedLoopRun runClosedLoop(const ClosedLoopRunSpec& spec) {
  ClosedLoopRun run;
  session::SessionOptions opt = spec.session;
  opt.stepped = true;
  const std::string recordDir = opt.recordDir;
  bool recordLater = !recordDir.empty() && spec.recordFrom_s > 0;
  if (recordLater) opt.recordDir.clear();
  auto session = session::LiveSession::create(opt, run.error);
  if (!session) return run;
  run.error.clear();
  session->control().setMode(spec.mode);
  run.planner = builtinParamTable().find("planner.kind") ? session->params().getChoice("planner.kind") : "force_field";
  const auto sim = session->simulation();
  if (!sim) {
    run.error = "the closed loop needs a simulated scenario";
    return run;
  }
  run.scenario = std::make_unique<sim::Scenario>(sim->scenario());
  const sim::World& world = run.scenario->world;
  run.recorder = std::make_unique<ClosedLoopRecorder>(world, run.scenario->robot.radius_m, sim->truePose());
  if (!world.movers.empty())
    run.recorder->setMoverDistance([sim, &world](double x, double y) {
      double d = 1e9;
      const auto poses = sim->moverPoses();
      for (std::size_t i = 0; i < poses.size() && i < world.movers.size(); ++i)
        for (const auto& part : sim::moverParts(world.movers[i], poses[i]))
          d = std::min(d, sim::partDistance(part, {x, y}));
      return d;
    });
  const CameraModel cam = session->camera();
  const std::string mode = toString(spec.mode);
  const long long ticks = static_cast<long long>(spec.minutes * 60.0 * opt.controlRate_hz + 0.5) + 1;
  const auto t0 = std::chrono::steady_clock::now();
  for (long long k = 0; k < ticks; ++k) {
    if (spec.operatorInput && spec.mode != DriveMode::Autonomous) {
      const double t = static_cast<double>(k) / opt.controlRate_hz;
      session->control().operatorCommand(spec.operatorInput(t), t);
    }
    if (recordLater && static_cast<double>(k) / opt.controlRate_hz >= spec.recordFrom_s) {
      recordLater = false;
      if (std::string err = session->startRecording(recordDir); !err.empty()) {
        run.error = err;
        return run;
      }
    }
    const session::StepReport rep = session->stepControlPeriod();
    run.recorder->record(rep.t_s, sim->truePose(), rep.output.command, sim->inCollision(), mode, run.planner);
    run.recorder->classifyCollisions({[&cam](double x, double y, double z) { return inCameraView(cam, x, y, z); },
                                      [&rep](double x, double y) { return mapHolds(rep.latest, x, y); }});
    if (spec.progress) spec.progress(k + 1, ticks);
  }
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.recorder->setMoverDistance({});  // the session (and its simulator) ends here
  return run;
}

}  // namespace sightline::eval
