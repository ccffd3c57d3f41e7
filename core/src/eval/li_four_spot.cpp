// Li et al.'s Tables 1 and 2 (seed 001 sec. V) in the simulator; see li_four_spot.hpp.
#include "sightline/eval/li_four_spot.hpp"

#include <cmath>

#include "sightline/sim/ceiling_camera.hpp"
#include "sightline/sim/laser_rig.hpp"
#include "sightline/sim/renderer.hpp"

namespace sightline::eval {

namespace {

struct PaperRow {
  const char* label;
  double tx, ty, mx, my, errCm, errPct;
};
// Table 2: ground truth, the paper's "relative map coordinate", error (cm, %); x to the right, y ahead.
const PaperRow kTable2[] = {
    {"(a)", 25, 178, 25.52, 182.17, 4.2, 2.28},    {"(b)", 17, 164, 19.1, 168.06, 4.26, 2.7},
    {"(c)", 12, 152, 12.95, 153.01, 1.08, 0.9},    {"(d)", 4, 140, 6.55, 140.09, 0.19, 1.82},
    {"(e)", 2, 125, 4.97, 122.97, 1.95, 2.9},      {"(f)", -53, 230, -50.30, 255.55, 24.42, 10.89},
    {"(g)", -44, 210, -45.06, 233.38, 23.13, 10.9}, {"(h)", -24, 171, -21.61, 176.47, 5.11, 3.46},
    {"(i)", -12, 150, -12.55, 150.56, 0.6, 0.52},  {"(j)", -8, 138, -6.48, 135.05, 3.02, 2.4},
    {"(j)", 26, 251, 25.07, 261.47, 10.3, 4.16},   {"(k)", -14, 127, -11.55, 121.90, 5.32, 4.4},
    {"(k)", 20, 229, 19.21, 238.31, 9.21, 4.06},   {"(l)", 18, 210, 21.27, 218.90, 9.16, 4.45},
    {"(m)", 7, 194, 7.54, 206.12, 12.13, 5.17},    {"(n)", 7, 176, 6.11, 186.38, 10.34, 5.9},
    {"(o)", -18, 160, -14.26, 163.67, 3.28, 3.24}, {"(p)", -15, 147, -13.75, 145.14, 1.97, 1.51},
    {"(q)", -18, 138, -16.54, 135.05, 3.1, 2.37},  {"(r)", -9, 128, -9.64, 125.15, 2.79, 2.22},
};
// Table 1: arena coordinates (X along the hallway, Y from the left wall), cm.
const PaperRow kTable1[] = {
    {"Point I", 1104, 120, 1102, 119, 2.1, 0.2},
    {"Point II", 1252, 73, 1260, 71, 7.87, 0.6},
    {"Point III", 1342, 163, 1358, 161, 15.6, 1.2},
};
// The targets: A4-sized paper bags (depth along the view, width, height).
constexpr double kBagDepth = 0.10, kBagWidth = 0.25, kBagHeight = 0.30;
const cv::Vec3f kBagColour{0.75f, 0.25f, 0.10f};  // BGR

CameraModel liWebcam(double height_m, double pitch_deg, double x_m) {
  CameraModel c = CameraModel::withFov(640, 480, 56.0);
  c.name = "li_webcam";
  c.fx = 598.36, c.fy = 600.76, c.cx = 318, c.cy = 264.19;  // eq 22 (images undistorted, eqs 16-21)
  c.mount.height_m = height_m, c.mount.pitch_deg = pitch_deg, c.mount.x_m = x_m;
  return c;
}

void addWall(sim::World& w, double ax, double ay, double bx, double by, double h) {
  sim::Wall x;
  x.a = {ax, ay}, x.b = {bx, by}, x.height_m = h;
  w.walls.push_back(x);
}

LiRow paperRow(const PaperRow& p) {
  LiRow r;
  r.label = p.label;
  r.truth_cm = {p.tx, p.ty};
  r.paper_cm = {p.mx, p.my};
  r.paperErr_cm = p.errCm, r.paperErr_pct = p.errPct;
  return r;
}

void score(LiRow& r) {
  if (!r.ours_cm) return;
  r.err_cm = liRangeError(*r.ours_cm, r.truth_cm);
  r.err_pct = 100 * liRelativeError(*r.ours_cm, r.truth_cm);
  if (r.eq7_cm) r.eq7_pct = 100 * liRelativeError(*r.eq7_cm, r.truth_cm);
}

}  // namespace

sim::Scenario liRigScenario() {
  sim::Scenario s;
  s.name = "li_rig";
  s.description = "Seed 001 Table 2: a webcam 0.5 m up (the paper's intrinsics) and four parallel laser pointers";
  s.camera = liWebcam(0.5, 17.0, 0.10);
  addWall(s.world, -1, -2, 6, -2, 0.5);
  addWall(s.world, 6, -2, 6, 2, 0.5);
  addWall(s.world, 6, 2, -1, 2, 0.5);
  addWall(s.world, -1, 2, -1, -2, 0.5);
  s.world.light.shadows = false;  // the targets are found by differencing with the empty floor
  s.laserRig.enabled = true;
  return s;
}

sim::Scenario liCeilingScenario() {
  sim::Scenario s;
  s.name = "li_ceiling";
  s.description = "Seed 001 Table 1: a 16 x 2.4 m hallway under a webcam 2.8 m up (the paper's intrinsics)";
  s.camera = liWebcam(0.5, 17.0, 0.10);
  addWall(s.world, 0, 0, 16, 0, 1.0);  // the left wall (seen from the camera), arena Y = 0
  addWall(s.world, 16, 0, 16, -2.4, 1.0);
  addWall(s.world, 16, -2.4, 0, -2.4, 1.0);
  addWall(s.world, 0, -2.4, 0, 0, 1.0);
  s.world.light.shadows = false;
  sim::OverheadCamera& oc = s.overhead;
  oc.enabled = true;
  oc.camera = liWebcam(2.8, 43.0, 9.0);
  oc.camera.name = "li_ceiling";
  oc.camera.mount.y_m = -1.2;
  oc.leftWall_m = 0;
  oc.tileX_m = 10.8, oc.tileY_m = 0.9, oc.tileLength_m = 0.6, oc.tileWidth_m = 0.6;
  for (const PaperRow& p : kTable1) {
    sim::Box b;
    b.centre = oc.worldFromArena({p.tx / 100 + kBagDepth / 2, p.ty / 100});
    b.sx_m = kBagDepth, b.sy_m = kBagWidth, b.sz_m = kBagHeight, b.colour = kBagColour;
    s.world.boxes.push_back(b);
  }
  s.start = {2.0, -1.2, 0.0};
  return s;
}

std::vector<Eigen::Vector2d> liCeilingRobotPoses() { return {{11.3, 0.45}, {11.8, 1.6}, {12.3, 0.45}, {12.7, 1.7}}; }

LiRigRun runLiTable2(const sim::Scenario& s, double pitchDrift_deg, const std::optional<FourSpots>& measured) {
  LiRigRun run;
  const CameraModel& cam = s.camera;
  const LaserRig& rig = s.laserRig;
  if (!rig.enabled) {
    run.error = "scenario " + s.name + " has no laser_rig";
    return run;
  }
  const Pose2D pose = s.start;
  cv::Mat3b floor;
  sim::Renderer(s.world, cam).renderImage(pose, floor, 1);
  cv::Mat3b lit = floor.clone();
  sim::drawLaserSpots(lit, s.world, cam, rig, pose);
  // The paper builds the lines once, on the empty floor, before the robot moves.
  if (measured) {
    run.spots.spots = measured;
    run.spotsMeasured = true;
  } else {
    run.spots = findFourSpots(lit, rigRois(cam, rig));
  }
  const auto truth = sim::laserSpots(s.world, cam, rig, pose);
  for (int i = 0; i < 4; ++i) run.spotTruth[i] = truth[i].pixel;
  if (!run.spots.spots) {
    run.error = run.spots.error;
    return run;
  }
  FourSpots und;
  for (int i = 0; i < 4; ++i) und.px[i] = undistortToPixel(cam, run.spots.spots->px[i]);
  const auto m = Mibdm::fromSpots(und, MibdmSetup::fromCamera(cam, 0.5 * rig.spacing_m, -cam.mount.x_m), run.error);
  if (!m) return run;
  run.pitchTrue_deg = cam.mount.pitch_deg;
  run.pitchSpots_deg = m->pitch_rad() * 180 / M_PI;
  run.yawSpots_deg = m->yaw_rad() * 180 / M_PI;
  const double c = std::cos(pose.theta_rad), sn = std::sin(pose.theta_rad);
  CameraModel seen = cam;
  seen.mount.pitch_deg += pitchDrift_deg;
  cv::Mat3b floorSeen = floor;
  if (pitchDrift_deg != 0) sim::Renderer(s.world, seen).renderImage(pose, floorSeen, 1);
  for (const PaperRow& p : kTable2) {
    LiRow r = paperRow(p);
    sim::World w = s.world;
    sim::Box b;  // the bag's front face bottom centre at the table's point (x to the right, y ahead)
    const Eigen::Vector2d rel(p.ty / 100 + kBagDepth / 2, -p.tx / 100);
    b.centre = {pose.x_m + c * rel.x() - sn * rel.y(), pose.y_m + sn * rel.x() + c * rel.y()};
    b.yaw_rad = pose.theta_rad;
    b.sx_m = kBagDepth, b.sy_m = kBagWidth, b.sz_m = kBagHeight, b.colour = kBagColour;
    w.boxes.push_back(b);
    cv::Mat3b img;
    sim::Renderer(w, seen).renderImage(pose, img, 1);
    const auto feet = sim::changedRegionFeet(img, floorSeen, 40);
    if (feet.empty()) {
      r.error = "target not found in the image";
      run.rows.push_back(r);
      continue;
    }
    Eigen::Vector2d foot = feet.front();
    for (const auto& f : feet)
      if (f.y() > foot.y()) foot = f;
    const Eigen::Vector2d u = undistortToPixel(cam, foot);
    r.inVisualDomain = m->inVisualDomain(u.y());
    if (m->nqp(u.y()) > 1) {
      const double lateral = rig.y_m + m->setup().halfSpacing_m - m->fromLeftLine(u.x(), u.y());
      r.ours_cm = Eigen::Vector2d(-lateral, m->distance(u.y())) * 100;
      r.eq7_cm = Eigen::Vector2d(-lateral, m->distanceEq7(u.y())) * 100;
    } else {
      r.error = "target above the lines' vanishing row";
    }
    score(r);
    run.rows.push_back(r);
  }
  return run;
}

LiCeilingRun runLiTable1(const sim::Scenario& s) {
  LiCeilingRun run;
  const sim::OverheadCamera& oc = s.overhead;
  if (!oc.enabled) {
    run.error = "scenario " + s.name + " has no overhead_camera";
    return run;
  }
  sim::World bare = s.world;  // the arena without its obstacles: the reference image
  bare.boxes.clear(), bare.cylinders.clear(), bare.balls.clear(), bare.movers.clear();
  const cv::Mat3b empty = sim::renderOverhead(bare, oc, std::nullopt, 0, 7);
  const sim::CeilingCalibration cal = sim::calibrateCeiling(empty, oc);
  if (!cal.mibdm) {
    run.error = cal.error;
    return run;
  }
  const auto fixes = sim::locateObstacles(sim::renderOverhead(s.world, oc, std::nullopt, 0, 7), empty, cal, oc);
  for (const PaperRow& p : kTable1) {
    LiRow r = paperRow(p);
    double best = 0.5;  // metres: the nearest detection within
    for (const auto& f : fixes)
      if (f.arena && (*f.arena * 100 - r.truth_cm).norm() / 100 < best) {
        best = (*f.arena * 100 - r.truth_cm).norm() / 100;
        r.ours_cm = *f.arena * 100;
        r.inVisualDomain = f.inVisualDomain;
      }
    if (!r.ours_cm) r.error = "no obstacle found near the point";
    score(r);
    run.rows.push_back(r);
  }
  for (const Eigen::Vector2d& a : liCeilingRobotPoses()) {
    LiRow r;
    r.label = "robot";
    r.truth_cm = a * 100;
    const Eigen::Vector2d w = oc.worldFromArena(a);
    const auto fix = sim::locateRobot(sim::renderOverhead(s.world, oc, Pose2D{w.x(), w.y(), 0.3}, s.robot.radius_m, 7),
                                      cal, oc);
    if (fix.arena) r.ours_cm = *fix.arena * 100;
    r.inVisualDomain = fix.inVisualDomain;
    r.error = fix.error;
    score(r);
    run.robot.push_back(r);
  }
  return run;
}

}  // namespace sightline::eval
