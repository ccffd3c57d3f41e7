#pragma once
// Clarke's ranging experiment (seed 003 sec. 9.1) in the simulator: five orange
// balls at -60, -30, 0, 30, 60 deg from the camera, moved from 500 mm to 100 mm
// in 50 mm steps; at each position the perceived distance to each ball (the
// nearest floor contact in the ball's image columns) is compared with the
// actual distance (camera to ball centre, as Clarke measured it).
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/params.hpp"
#include "sightline/geometry/contact.hpp"
#include "sightline/sim/world.hpp"

namespace sightline {

// Image columns a ball covers (its silhouette, sampled), clipped to the image.
// `inView` false if no part of it projects into the image.
struct ColumnSpan {
  int u0 = 0, u1 = -1;
  bool inView = false;
};
ColumnSpan ballColumnSpan(const CameraModel& cam, const sim::Ball& ball, const Pose2D& robotPose = {});

// The nearest hit contact among columns [u0, u1]: its horizontal distance from
// the camera's optical centre (robot frame); NaN if no column there has a hit.
double perceivedDistance(const std::vector<FloorContact>& contacts, const CameraModel& cam, const ColumnSpan& span);

struct RangingMethod {
  std::string name;
  ParamValues params;        // detector selection for Pipeline::process
  bool groundTruth = false;  // use the renderer's label instead of a detector (geometric limit)
};

struct RangingResult {
  std::vector<double> distances_m;     // actual, as set in the scene (descending, as Clarke moved them)
  std::vector<double> bearings_deg;    // of the balls
  std::vector<std::string> methods;
  // perceived_m[method][distance][ball]; NaN = the ball was not detected
  std::vector<std::vector<std::vector<double>>> perceived_m;
  // Mean over the detected balls of |perceived - actual| / actual, per method and distance.
  std::vector<std::vector<double>> meanRelError;
  std::vector<std::vector<int>> missed;  // balls with no contact, per method and distance
  int framesPerPosition = 0;
  double overallMeanRelError(size_t method) const;  // mean of meanRelError over distances
};

// Clarke's distances: 0.50, 0.45, ... 0.10 m.
std::vector<double> clarkeRangingDistances();

// Renders the ranging scene (sim::rangingScenario) at each distance,
// `framesPerPosition` frames each (different sensor noise; Clarke averaged
// three photos), runs each method on them and averages the perceived distance
// per ball over the frames. `progress(done, total)` after each position.
RangingResult runRangingExperiment(const std::vector<RangingMethod>& methods, const std::vector<double>& distances_m,
                                   int framesPerPosition,
                                   const std::function<void(int, int)>& progress = nullptr);

// Two panels: perceived vs actual distance (mean over the balls, with the
// spread over the balls as bars) and mean error % vs distance, with Clarke's
// reported averages (23 % colour, 16 % edge) as reference lines.
cv::Mat3b drawRangingPlot(const RangingResult& r);

}  // namespace sightline
