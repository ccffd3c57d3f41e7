// The shared part of every planner: the obstacle view (local map + short
// memory of near obstacles and bumps), and the governor that turns a
// planner's wish into a safe command — slowing with the footprint's free
// travel, refusing to drive into what the map holds or into the unknown, and
// Clarke's stop-and-rotate (003 ch. 8: "stop and rotate on the spot until a
// clear path has been found"), committed to one direction until clear.
#include <algorithm>
#include <cmath>
#include <map>

#include "sightline/control/planner.hpp"

namespace sightline {

GovernorSettings GovernorSettings::fromParams(const ParamValues& p) {
  GovernorSettings g;
  g.robotRadius_m = p.get("planner.robot_radius_m");
  g.margin_m = p.get("planner.margin_m");
  g.stopClearance_m = p.get("planner.stop_clearance_m");
  g.slowClearance_m = std::max(g.stopClearance_m + 0.01, p.get("planner.slow_clearance_m"));
  g.resumeClearance_m = std::max(g.stopClearance_m, p.get("planner.resume_clearance_m"));
  g.rotate_radps = p.get("planner.rotate_speed_radps");
  g.decel_mps2 = p.get("planner.decel_mps2");
  g.minKnownFraction = p.get("planner.min_known_fraction");
  g.mapMinLogOdds = p.get("planner.map_min_logodds");
  g.memory_s = p.get("planner.memory_s");
  g.commit_s = p.get("planner.commit_s");
  return g;
}

// Odometry-frame points of obstacles seen near the robot (and of bumps), kept
// for memory_s whatever later frames say: a wall close enough to fill the
// bottom of the image is easily learned as floor (Clarke 003 ch. 6 fail case),
// so an empty view right after a near obstacle is not trusted.
struct PlannerHost::Memory {
  struct Entry {
    double x, y, t;
  };
  std::map<long long, Entry> points;
  static long long key(double x, double y) {
    const long long i = static_cast<long long>(std::floor(x / 0.02)), j = static_cast<long long>(std::floor(y / 0.02));
    return i * 1000003LL + j;
  }
  void add(double x, double y, double t) { points[key(x, y)] = {x, y, t}; }
  void expire(double t, double maxAge_s, const Pose2D& at) {
    for (auto it = points.begin(); it != points.end();) {
      const bool old = t - it->second.t > maxAge_s || t < it->second.t - 1.0;  // also a clock jump back
      const bool far = std::hypot(it->second.x - at.x_m, it->second.y - at.y_m) > 2.0;
      it = old || far ? points.erase(it) : std::next(it);
    }
  }
};

PlannerHost::PlannerHost() : memory_(std::make_unique<Memory>()) {}
PlannerHost::~PlannerHost() = default;

void PlannerHost::reset() {
  if (planner_) planner_->reset();
  memory_->points.clear();
  rotateDir_ = lastRotateDir_ = 0;
  lastRotateEnd_s_ = -1e9;
}

void PlannerHost::buildWorld(const PlannerInput& in, const GovernorSettings& g) {
  std::vector<FloorPoint> extra;
  const auto& pose = in.robot.odomPose;
  if (pose) {
    memory_->expire(in.robot.t_s, g.memory_s, *pose);
    const double c = std::cos(pose->theta_rad), s = std::sin(pose->theta_rad);
    for (const auto& [k, e] : memory_->points) {
      const double dx = e.x - pose->x_m, dy = e.y - pose->y_m;
      extra.push_back({c * dx + s * dy, -s * dx + c * dy});
    }
  }
  world_.build(*in.map, in.localMap, g.mapMinLogOdds, extra, 0.8 * g.robotRadius_m);
  if (!pose) return;
  const double c = std::cos(pose->theta_rad), s = std::sin(pose->theta_rad);
  auto remember = [&](double x, double y) { memory_->add(pose->x_m + c * x - s * y, pose->y_m + s * x + c * y, in.robot.t_s); };
  const auto& pts = world_.obstaclePoints();
  for (size_t i = 0; i < world_.mapPointCount(); ++i)
    if (pts[i].range_m() < g.robotRadius_m + g.memoryRange_m) remember(pts[i].x_m, pts[i].y_m);
  if (in.robot.bumped || in.robot.stalled) {
    // The robot touched something it did not see: remember a short arc across
    // its front (or its back when it was reversing).
    const double dir = in.robot.measured && in.robot.measured->v_mps < -0.01 ? -1.0 : 1.0;
    for (double a = -0.6; a <= 0.61; a += 0.15)
      remember(dir * (g.robotRadius_m + 0.03) * std::cos(a), (g.robotRadius_m + 0.03) * std::sin(a));
  }
}

namespace {
// Which way to rotate: the side whose rays (30..150 deg off the heading) run freer.
int freerSide(const NavWorld& w, double radius, double preferW) {
  double left = 0, right = 0;
  for (double b = 0.5; b <= 2.6; b += 0.3) {
    left += w.rayClear(b, radius, 1.5);
    right += w.rayClear(-b, radius, 1.5);
  }
  if (std::abs(left - right) < 0.05) return preferW < 0 ? -1 : 1;
  return left > right ? 1 : -1;
}
}  // namespace

namespace {
// Nearest floor the camera sees straight ahead (bottom image row, within the
// footprint's width): anything nearer is in the blind zone.
double nearestVisibleFloorAhead(const AnalyticGroundModel& ground, double halfWidth_m) {
  double best = 1e9;
  for (int v = ground.height() - 1; v >= ground.height() - 2 && v >= 0; --v)
    for (int u = 0; u < ground.width(); ++u) {
      if (!ground.seesFloor(u, v)) continue;
      const FloorPoint p = ground.floorAtPixel(u, v);
      if (p.x_m > 0 && std::abs(p.y_m) <= halfWidth_m) best = std::min(best, p.x_m);
    }
  return best < 1e9 ? best : 0.0;
}
}  // namespace

void PlannerHost::govern(const PlannerInput& in, const GovernorSettings& gIn, PlannerOutput& out) {
  GovernorSettings g = gIn;
  const double radius = g.robotRadius_m + g.margin_m;
  // Stop relative to what the camera can see: an obstacle at (or nearer than)
  // the nearest visible floor always stops the robot, whatever the setting.
  g.stopClearance_m = std::max(g.stopClearance_m, nearestVisibleFloorAhead(*in.ground, g.robotRadius_m) - radius + 0.02);
  g.resumeClearance_m = std::max(g.resumeClearance_m, g.stopClearance_m + 0.1);
  g.slowClearance_m = std::max(g.slowClearance_m, g.stopClearance_m + 0.1);
  const Twist want = out.desired;
  const double t = in.robot.t_s;
  const Twist straight{1.0, 0.0};
  out.freerSide = freerSide(world_, radius, want.w_radps);
  const double sStraight = world_.sweep(straight, radius, g.lookahead_m);
  const bool knownStraight = world_.knownFreeFraction(straight, g.robotRadius_m, g.knownAhead_m) >= g.minKnownFraction;
  if (rotateDir_ != 0) {
    // Committed: keep turning the same way until the way ahead is clear with margin.
    if (sStraight >= g.resumeClearance_m && knownStraight) {
      lastRotateDir_ = rotateDir_;
      rotateDir_ = 0;
      lastRotateEnd_s_ = t;
    }
  }
  if (rotateDir_ == 0 && want.v_mps > 0) {
    const double s = world_.sweep(want, radius, g.lookahead_m);
    const bool known = world_.knownFreeFraction(want, g.robotRadius_m, g.knownAhead_m) >= g.minKnownFraction;
    out.clearAhead_m = s;
    if (s >= g.stopClearance_m && known) {
      // Slow with the free travel: linear between stop and slow clearance, and
      // never faster than can stop in it (v^2 = 2 a d).
      const double room = s - g.stopClearance_m;
      const double scale = std::clamp(room / (g.slowClearance_m - g.stopClearance_m), 0.0, 1.0);
      const double v = std::min({want.v_mps, want.v_mps * std::max(0.2, scale), std::sqrt(2 * g.decel_mps2 * room)});
      out.command = {v, want.w_radps};
      out.state = scale < 1 ? "slowing" : "cruise";
      return;
    }
    // Blocked (obstacle within the stop clearance, or nothing known ahead):
    // stop and rotate. Re-blocked soon after a turn: keep the same direction.
    rotateDir_ = (t - lastRotateEnd_s_ < g.commit_s && lastRotateDir_ != 0) ? lastRotateDir_ : out.freerSide;
  }
  if (rotateDir_ == 0 && want.v_mps <= 0 && want.w_radps != 0 &&
      (sStraight < g.stopClearance_m || !knownStraight)) {
    // The planner itself turns on the spot because the way is shut: the same
    // commitment holds (its own choice of side can flicker with the evidence).
    rotateDir_ = (t - lastRotateEnd_s_ < g.commit_s && lastRotateDir_ != 0) ? lastRotateDir_
                                                                           : (want.w_radps > 0 ? 1 : -1);
  }
  if (rotateDir_ != 0) {
    out.clearAhead_m = sStraight;
    out.command = {0.0, rotateDir_ * g.rotate_radps};
    out.state = rotateDir_ > 0 ? "stop-and-rotate left" : "stop-and-rotate right";
    return;
  }
  // The planner asks to turn in place or reverse: a disc turning in place sweeps
  // nothing; reversing is held to the map behind.
  out.clearAhead_m = sStraight;
  Twist cmd = want;
  if (cmd.v_mps < 0) {
    const double s = world_.sweep(cmd, radius, 0.5);
    if (s < g.stopClearance_m) cmd.v_mps = 0;
  }
  out.command = cmd;
  out.state = cmd.v_mps < 0 ? "reversing" : "turning";
}

PlannerOutput PlannerHost::step(const PlannerInput& in, const ParamValues& p) {
  PlannerOutput out;
  const std::string kind = p.getChoice("planner.kind");
  if (!planner_ || kind != kind_) {
    const PlannerInfo* info = findPlanner(kind);
    if (!info) info = &plannerRegistry().front();
    planner_ = info->make();
    kind_ = kind;
    rotateDir_ = 0;
  }
  out.planner = kind_;
  if (!in.map || !in.contacts || !in.intensity || !in.ground) {
    out.state = "no input";
    return out;
  }
  const GovernorSettings g = GovernorSettings::fromParams(p);
  buildWorld(in, g);
  out.force = ForceField::resultant(*in.intensity, *in.ground, p);  // every planner shows Clarke's force
  planner_->plan(in, world_, p, out);
  govern(in, g, out);
  return out;
}

}  // namespace sightline
