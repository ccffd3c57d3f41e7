// sightline-cli render: a simulator run written to disk with ground truth.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/eval/scripted_drive.hpp"
#include "sightline/sim/simulation.hpp"

namespace sightline::cli {
namespace {

int run(int argc, char** argv) {
  CLI::App app{"Render a simulator scenario to images with ground truth (masks, depth, poses)", "render"};
  std::string scenario, out;
  int frames = 0;
  double fps = 10.0;
  unsigned long long seed = 1;
  addScenarioOption(app, scenario);
  app.add_option("--frames", frames, "number of frames to render")->required()->check(CLI::Range(1, 1000000));
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--fps", fps, "simulated frame rate (robot motion between frames)")->check(CLI::Range(0.5, 200.0));
  app.add_option("--seed", seed, "noise seed (same seed, same images)");
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  std::string err;
  auto sc = loadScenario(scenario, err);
  if (!sc) return fail("render", err);
  for (const char* sub : {"images", "gt_masks", "depth"}) {
    err = makeDirs(out + "/" + sub);
    if (!err.empty()) return fail("render", err);
  }
  err = writeCameraFile(out + "/camera.yaml", sc->camera);
  if (!err.empty()) return fail("render", err);
  {
    std::ofstream js(out + "/scenario.json");
    js << sim::scenarioToJson(*sc);
  }
  std::ofstream poses(out + "/poses.csv");
  if (!poses) return fail("render", "cannot write '" + out + "/poses.csv'");
  poses << "frame,t_s,x_m,y_m,theta_rad\n";

  sim::Simulation simulation(*sc, seed);
  ScriptedDrive drive(*sc);
  Progress progress("render", frames);
  const double dt = 1.0 / fps;
  for (int i = 0; i < frames; ++i) {
    sim::RenderOutput gt;
    const Frame f = simulation.renderFrame(&gt);
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    cv::Mat depthMm;
    gt.depth_m.convertTo(depthMm, CV_16U, 1000.0);  // saturates beyond 65.5 m
    if (!cv::imwrite(out + "/images/" + name, f.image) || !cv::imwrite(out + "/gt_masks/" + name, gt.label) ||
        !cv::imwrite(out + "/depth/" + name, depthMm))
      return fail("render", "cannot write frame " + std::to_string(i) + " into '" + out + "'");
    const Pose2D p = simulation.truePose();
    char line[160];
    std::snprintf(line, sizeof line, "%d,%.4f,%.5f,%.5f,%.6f\n", i, simulation.time_s(), p.x_m, p.y_m, p.theta_rad);
    poses << line;
    // Move the robot on to the next frame's pose.
    const double steps = std::ceil(dt / 0.01);
    for (int k = 0; k < steps; ++k) {
      simulation.setCommand(drive.command(simulation.time_s(), simulation.truePose(), simulation.inCollision()));
      simulation.step(dt / steps);
    }
    progress.update(i + 1);
  }
  progress.finish();
  std::printf("rendered %d frames of '%s' into %s (%d collisions)\n", frames, sc->name.c_str(), out.c_str(),
              simulation.collisions());
  return 0;
}

Register reg({"render", "render a simulator scenario with ground truth to a folder", run});

}  // namespace
}  // namespace sightline::cli
