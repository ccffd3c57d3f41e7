// The shared part of every planner: the obstacle view (local map + short
// memory of near obstacles and bumps), and the governor that turns a
// planner's wish into a safe command — slowing with the footprint's free
// travel, refusing to drive into what the map holds or into the unknown, and
// Clarke's stop-and-rotate (003 ch. 8: "stop and rotate on the spot until a
// clear path has been found"), committed to one direction until clear.
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "sightline/control/planner.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kPlannerCommitS{"planner.commit_s"};
const DoubleParam kPlannerDecelMps2{"planner.decel_mps2"};
const ChoiceParam kPlannerKind{"planner.kind"};
const DoubleParam kPlannerLatencyS{"planner.latency_s"};
const DoubleParam kPlannerMapMinLogodds{"planner.map_min_logodds"};
const DoubleParam kPlannerMarginM{"planner.margin_m"};
const DoubleParam kPlannerMemoryS{"planner.memory_s"};
const DoubleParam kPlannerMinKnownFraction{"planner.min_known_fraction"};
const DoubleParam kPlannerMinObstacleHeightM{"planner.min_obstacle_height_m"};
const DoubleParam kPlannerResumeClearanceM{"planner.resume_clearance_m"};
const DoubleParam kPlannerRobotRadiusM{"planner.robot_radius_m"};
const DoubleParam kPlannerRotateSpeedRadps{"planner.rotate_speed_radps"};
const DoubleParam kPlannerSlowClearanceM{"planner.slow_clearance_m"};
const DoubleParam kPlannerStopClearanceM{"planner.stop_clearance_m"};

constexpr double kMemoryMaxTurn_radps = 0.5;  // frames turning faster add nothing to the near-obstacle memory
constexpr double kExploreMargin_m = 0.05;  // after a fruitless full turn: resume with this much free travel
// After two fruitless full turns (every heading shut within the stop
// clearance: a floor pattern of flat blobs taken for obstacles, say), creep:
// this slowly, this far, along the first heading with this much free travel
// for the footprint, then look round again from the new place.
constexpr double kCreep_mps = 0.08;
constexpr double kCreepDistance_m = 0.15;
constexpr double kCreepMinFree_m = 0.06;
constexpr double kCrawl_mps = 0.05;  // the unverified-floor limit never goes below this (the known-ahead test gates motion)
constexpr double kBlindExtendHeight_m = 0.05;  // obstacles at the bottom edge this tall are extended into the blind zone
// A bump is kept until the robot has driven this far since (odometry drifts
// with distance, about 2 % of it: a few centimetres to 0.2 m by then).
constexpr double kBumpMemory_m = 10.0;
// The frames of one contact: its bump arcs this close in time to the newest are the last contact's.
constexpr double kLastContact_s = 0.25;
}  // namespace

GovernorSettings GovernorSettings::fromParams(const ParamValues& p) {
  GovernorSettings g;
  g.robotRadius_m = p.get(kPlannerRobotRadiusM);
  g.margin_m = p.get(kPlannerMarginM);
  g.stopClearance_m = p.get(kPlannerStopClearanceM);
  g.slowClearance_m = std::max(g.stopClearance_m + 0.01, p.get(kPlannerSlowClearanceM));
  g.resumeClearance_m = std::max(g.stopClearance_m, p.get(kPlannerResumeClearanceM));
  g.rotate_radps = p.get(kPlannerRotateSpeedRadps);
  g.decel_mps2 = p.get(kPlannerDecelMps2);
  g.latency_s = p.get(kPlannerLatencyS);
  g.minKnownFraction = p.get(kPlannerMinKnownFraction);
  g.mapMinLogOdds = p.get(kPlannerMapMinLogodds);
  g.memory_s = p.get(kPlannerMemoryS);
  g.commit_s = p.get(kPlannerCommitS);
  g.minHeight_m = p.get(kPlannerMinObstacleHeightM);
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
  // Bumps: odometry points where the robot touched something. Kept by distance
  // driven, not by time: the camera did not see what was touched, so it will
  // not see it on the next approach either.
  struct Bump {
    double x, y, odometer_m, t;
  };
  std::map<long long, Bump> bumps;
  double odometer_m = 0;            // path length of the odometry poses seen
  std::optional<Pose2D> lastPose;  // the previous frame's odometry, for the turn rate
  double lastT = 0;
  static long long key(double x, double y) {
    const long long i = static_cast<long long>(std::floor(x / 0.02)), j = static_cast<long long>(std::floor(y / 0.02));
    return i * 1000003LL + j;
  }
  void add(double x, double y, double t) { points[key(x, y)] = {x, y, t}; }
  void addBump(double x, double y, double t) { bumps[key(x, y)] = {x, y, odometer_m, t}; }
  void expireBumps() {
    for (auto it = bumps.begin(); it != bumps.end();)
      it = odometer_m - it->second.odometer_m > kBumpMemory_m ? bumps.erase(it) : std::next(it);
  }
  // A bump's arc is wider than what was touched (a leg): among several (under
  // a chair) the arcs can close every way out. After a fruitless full turn the
  // bumps older than the near-obstacle memory are let go — but never the last
  // contact's (the frames of its held flag): what was touched last is still
  // there, and the camera did not see it (a wall whose foot is in the blind
  // zone). Letting it go sent the robot straight back into it after each turn.
  void releaseOldBumps(double t, double maxAge_s) {
    double newest = -1e300;
    for (const auto& [k, b] : bumps)
      if (!(t < b.t - 1.0)) newest = std::max(newest, b.t);
    for (auto it = bumps.begin(); it != bumps.end();) {
      const Bump& b = it->second;
      const bool jumpedBack = t < b.t - 1.0, last = !jumpedBack && b.t >= newest - kLastContact_s;
      it = !last && (t - b.t > maxAge_s || jumpedBack) ? bumps.erase(it) : std::next(it);
    }
  }
  void expire(double t, double maxAge_s, const Pose2D& at) {
    for (auto it = points.begin(); it != points.end();) {
      const bool old = t - it->second.t > maxAge_s || t < it->second.t - 1.0;  // also a clock jump back
      const bool far = std::hypot(it->second.x - at.x_m, it->second.y - at.y_m) > 2.0;
      it = old || far ? points.erase(it) : std::next(it);
    }
  }
};

// Verdicts "this odometry cell holds something flat" from the frames that saw
// it, so that a floor marking the map holds keeps being ignored after it
// has passed into the blind zone under the camera.
struct PlannerHost::Heights {
  struct Verdict {
    bool flat;
    double t;
  };
  // Looked up several times per map cell per frame: hashed, not a tree. A
  // verdict older than 30 s (or written after a clock jump back) is gone for
  // find(); the memory is swept once a second, not every frame.
  std::unordered_map<long long, Verdict> cells;
  double newest = -1e300, swept = -1e300;
  static long long key(double x, double y) {
    const long long i = static_cast<long long>(std::floor(x / 0.04)), j = static_cast<long long>(std::floor(y / 0.04));
    return i * 1000003LL + j;
  }
  static bool live(const Verdict& v, double t) { return !(t - v.t > 30.0 || t < v.t - 1.0); }
  const Verdict* find(long long k, double t) const {
    const auto it = cells.find(k);
    return it != cells.end() && live(it->second, t) ? &it->second : nullptr;
  }
  void set(long long k, bool flat, double t) {
    cells[k] = {flat, t};
    newest = std::max(newest, t);
  }
  void clear() { cells.clear(), newest = swept = -1e300; }
  // A verdict once dead stays dead as the clock runs on, unless the clock
  // jumps back past it: then the sweep is at once.
  void expire(double t) {
    if (!(t < newest - 1.0) && t - swept < 1.0 && t >= swept) return;
    newest = -1e300;
    for (auto it = cells.begin(); it != cells.end();)
      if (live(it->second, t)) newest = std::max(newest, it->second.t), ++it;
      else it = cells.erase(it);
    swept = t;
  }
};

namespace {
// The share of the rows from v0 (an obstacle pixel at column u0) up to vt that
// hold an obstacle pixel on the image of the vertical through that point: the
// segment from (u0, v0) to (ut, vt), the projection of a point the test height
// above it (one column either side, for rounding). Off the image centre a
// vertical is not an image column, and a floor line (grout, a tile edge)
// slanting across a column fills the column but leaves the vertical.
double verticalFill(const cv::Mat1b& mask, int u0, int v0, double ut, int vt) {
  if (vt >= v0) return mask(v0, u0) ? 1.0 : 0.0;
  int hits = 0;
  for (int v = vt; v <= v0; ++v) {
    const double f = static_cast<double>(v0 - v) / (v0 - vt);
    const int u = static_cast<int>(std::lround(u0 + f * (ut - u0)));
    bool hit = false;
    for (int du = -1; du <= 1 && !hit; ++du) {
      const int uu = u + du;
      hit = uu >= 0 && uu < mask.cols && mask(v, uu);
    }
    hits += hit;
  }
  return static_cast<double>(hits) / (v0 - vt + 1);
}
}  // namespace

PlannerHost::PlannerHost() : memory_(std::make_unique<Memory>()), heights_(std::make_unique<Heights>()) {}
PlannerHost::~PlannerHost() = default;

void PlannerHost::reset() {
  if (planner_) planner_->reset();
  memory_->points.clear();
  memory_->bumps.clear();
  memory_->odometer_m = 0;
  memory_->lastPose.reset();
  rotateTurned_rad_ = 0;
  rotateLastTheta_.reset();
  heights_->clear();
  rotateDir_ = lastRotateDir_ = 0;
  lastRotateEnd_s_ = -1e9;
  creepLeft_m_ = 0;
  creepLast_.reset();
}

// Obstacles stand up from the floor: a map cell that this frame sees as
// obstacle only in a thin band (its obstacle pixels do not reach the row where
// a point min_obstacle_height above it appears) is a floor marking — tile
// grout at the bottom of the image, a light tile — not something to brake for.
// Cells this frame sees as floor keep their map evidence (a wall close enough
// to fill the image is easily learned as floor); out of view the last verdict holds.
bool PlannerHost::flatObstacle(const PlannerInput& in, const GovernorSettings& g, const RobotProjector& project,
                               double x, double y) {
  if (!(g.minHeight_m > 0) || !in.obstacleMask || in.obstacleMask->empty()) return false;
  const cv::Mat1b& mask = *in.obstacleMask;
  const CameraModel& cam = in.ground->camera();
  std::optional<long long> key;
  double ox = 0, oy = 0;
  if (in.robot.odomPose) {
    const Pose2D& p = *in.robot.odomPose;
    ox = p.x_m + std::cos(p.theta_rad) * x - std::sin(p.theta_rad) * y;
    oy = p.y_m + std::sin(p.theta_rad) * x + std::cos(p.theta_rad) * y;
    key = Heights::key(ox, oy);
  }
  // Out of view: flat if a verdict within a cell or so says flat and none there says tall.
  auto remembered = [&] {
    if (!key) return false;
    bool flat = false;
    for (double dx : {-0.04, 0.0, 0.04})
      for (double dy : {-0.04, 0.0, 0.04}) {
        const Heights::Verdict* h = heights_->find(Heights::key(ox + dx, oy + dy), in.robot.t_s);
        if (!h) continue;
        if (!h->flat && dx == 0 && dy == 0) return false;
        flat |= h->flat;
      }
    return flat;
  };
  const auto base = project({x, y, 0.0});
  if (!base || mask.cols != cam.width || mask.rows != cam.height) return remembered();
  const int u = static_cast<int>(std::lround(base->x())), v = static_cast<int>(std::lround(base->y()));
  if (u < 0 || u >= mask.cols || v < 0 || v >= mask.rows || !in.ground->seesFloor(u, v)) return remembered();
  const FloorPoint back = in.ground->floorAtPixel(u, v);
  if (std::hypot(back.x_m - x, back.y_m - y) > 0.05) return remembered();  // not really in view (beside the lens)
  // The obstacle's lowest pixel near the cell's pixel (the cell is 2 cm wide).
  int v0 = -1;
  for (int dv : {0, 1, -1, 2, -2, 3, -3}) {
    const int vv = std::clamp(v + dv, 0, mask.rows - 1);
    if (mask(vv, u)) {
      v0 = vv;
      break;
    }
  }
  if (v0 < 0) return remembered();  // seen as floor now: not trusted to clear it
  const auto top = project({x, y, g.minHeight_m});
  const int vt = top ? std::clamp(static_cast<int>(std::lround(top->y())), 0, v0) : 0;
  const double ut = top ? top->x() + (u - base->x()) : u;
  const bool flat = verticalFill(mask, u, v0, ut, vt) < 0.7;
  if (key) heights_->set(*key, flat, in.robot.t_s);
  return flat;
}

void PlannerHost::buildWorld(const PlannerInput& in, const GovernorSettings& g) {
  std::vector<FloorPoint> extra;
  const auto& pose = in.robot.odomPose;
  if (pose) {
    memory_->expire(in.robot.t_s, g.memory_s, *pose);
    const double c = std::cos(pose->theta_rad), s = std::sin(pose->theta_rad);
    if (memory_->lastPose) {
      const double step = std::hypot(pose->x_m - memory_->lastPose->x_m, pose->y_m - memory_->lastPose->y_m);
      if (std::isfinite(step) && step < 1.0) memory_->odometer_m += step;  // a jump is a glitch, not travel
    }
    memory_->expireBumps();
    const auto add = [&](double x, double y) {
      const double dx = x - pose->x_m, dy = y - pose->y_m;
      extra.push_back({c * dx + s * dy, -s * dx + c * dy});
    };
    for (const auto& [k, e] : memory_->points) add(e.x, e.y);
    for (const auto& [k, b] : memory_->bumps) add(b.x, b.y);
  }
  // An obstacle whose floor contact is at the bottom edge of the image starts
  // at or before the nearest floor the camera sees: it may reach into the blind
  // zone, so it is assumed to extend to just outside the footprint.
  const int H = in.ground->height();
  const RobotProjector project(in.ground->camera());
  const cv::Mat1b* mask = in.obstacleMask;
  const bool maskOk = mask && mask->rows == H && mask->cols == in.ground->width();
  for (const FloorContact& c : *in.contacts) {
    if (!c.hit || c.row < H - 3 || !maskOk || c.column < 0 || c.column >= mask->cols) continue;
    // Tall enough? (the test of flatObstacle, along the vertical through the contact, but
    // for kBlindExtendHeight_m: extending into the unseen zone is a strong
    // assumption, and a dark grout line slanting off the bottom edge fills a
    // column for a couple of centimetres' worth of rows, not for five)
    const auto top = project({c.point.x_m, c.point.y_m, kBlindExtendHeight_m});
    const int v0 = std::clamp(c.row, 0, H - 1);
    const int vt = top ? std::clamp(static_cast<int>(std::lround(top->y())), 0, v0) : 0;
    const auto base = project({c.point.x_m, c.point.y_m, 0.0});
    const double ut = top && base ? top->x() + (c.column - base->x()) : c.column;
    if (verticalFill(*mask, c.column, v0, ut, vt) < 0.7) continue;
    const double b = c.point.bearing_rad();
    for (double r = g.robotRadius_m + g.margin_m + 0.01; r < c.point.range_m(); r += 0.02)
      extra.push_back({r * std::cos(b), r * std::sin(b)});
  }
  heights_->expire(in.robot.t_s);
  world_.build(*in.map, in.localMap, g.mapMinLogOdds, extra, 0.8 * g.robotRadius_m,
               [&](double x, double y) { return flatObstacle(in, g, project, x, y); });
  if (!pose) return;
  // Turning fast (stop-and-rotate), a frame's near obstacles are the least
  // trustworthy (blur on a real camera, temporal cues disturbed by the rotation):
  // they are not remembered against later frames, else a phantom kept for
  // memory_s blocks the next heading too and the robot spins on the spot. What
  // was remembered before the turn stays; the map keeps its own evidence.
  double turn_radps = 0;
  if (memory_->lastPose && in.robot.t_s > memory_->lastT)
    turn_radps = std::abs(std::remainder(pose->theta_rad - memory_->lastPose->theta_rad, 2 * M_PI)) /
                 (in.robot.t_s - memory_->lastT);
  memory_->lastPose = *pose;
  memory_->lastT = in.robot.t_s;
  const bool trustFrame = turn_radps <= kMemoryMaxTurn_radps;
  const double c = std::cos(pose->theta_rad), s = std::sin(pose->theta_rad);
  auto remember = [&](double x, double y) { memory_->add(pose->x_m + c * x - s * y, pose->y_m + s * x + c * y, in.robot.t_s); };
  const auto& pts = world_.obstaclePoints();
  for (size_t i = 0; i < world_.mapPointCount() && trustFrame; ++i) {
    if (pts[i].range_m() >= g.robotRadius_m + g.memoryRange_m) continue;
    // Only what a frame has seen standing up is kept against later frames (see Heights).
    if (g.minHeight_m > 0 && in.obstacleMask) {
      const double ox = pose->x_m + c * pts[i].x_m - s * pts[i].y_m, oy = pose->y_m + s * pts[i].x_m + c * pts[i].y_m;
      const Heights::Verdict* h = heights_->find(Heights::key(ox, oy), in.robot.t_s);
      if (!h || h->flat) continue;
    }
    remember(pts[i].x_m, pts[i].y_m);
  }
  if (in.robot.bumped || in.robot.stalled) {
    // The robot touched something it did not see: remember a short arc across
    // its front (or its back when it was reversing).
    const double dir = in.robot.measured && in.robot.measured->v_mps < -0.01 ? -1.0 : 1.0;
    for (double a = -0.6; a <= 0.61; a += 0.15) {
      const double x = dir * (g.robotRadius_m + 0.03) * std::cos(a), y = (g.robotRadius_m + 0.03) * std::sin(a);
      memory_->addBump(pose->x_m + c * x - s * y, pose->y_m + s * x + c * y, in.robot.t_s);
    }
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
// The fastest speed that can still stop within `room_m`: v*latency (travelled
// before the loop reacts) + v^2 / 2a (braking) <= room.
double stoppingSpeed(double room_m, double decel_mps2, double latency_s) {
  if (!(room_m > 0)) return 0;
  const double a = std::max(1e-3, decel_mps2), at = a * std::max(0.0, latency_s);
  return -at + std::sqrt(at * at + 2 * a * room_m);
}

// Nearest floor the camera sees straight ahead (bottom image row, within the
// footprint's width): anything nearer is in the blind zone.
double nearestVisibleFloorAhead(const GroundModel& ground, double halfWidth_m) {
  double best = 1e9;
  for (int v = ground.height() - 1; v >= ground.height() - 2 && v >= 0; --v)
    for (int u = 0; u < ground.width(); ++u) {
      if (!ground.seesFloor(u, v)) continue;
      const FloorPoint p = ground.floorAtPixel(u, v);
      if (p.x_m > 0 && std::abs(p.y_m) <= halfWidth_m) best = std::min(best, p.x_m);
    }
  return best < 1e9 ? best : 0.0;
}
// The forward speed along `want` with free travel `s` (at least the stop
// clearance): slow with the free travel, linear between stop and slow
// clearance, and never faster than can stop in it after the loop's latency.
// Nor faster than can stop before the footprint leaves the floor the map holds
// as seen free (the blind zone under the camera excepted): no fast drive into
// what the camera has not looked at.
double governedSpeed(const NavWorld& world, const Twist& want, double s, double radius, double nearestSeen_m,
                     const GovernorSettings& g) {
  const double room = s - g.stopClearance_m;
  const double scale = std::clamp(room / (g.slowClearance_m - g.stopClearance_m), 0.0, 1.0);
  const double verified = world.verifiedTravel(want, g.robotRadius_m, nearestSeen_m, g.lookahead_m);
  const double vSeen = stoppingSpeed(verified - radius, g.decel_mps2, g.latency_s);
  return std::min({want.v_mps, want.v_mps * std::max(0.2, scale), stoppingSpeed(room, g.decel_mps2, g.latency_s),
                   std::max(kCrawl_mps, vSeen)});
}
}  // namespace

void PlannerHost::govern(const PlannerInput& in, const GovernorSettings& gIn, PlannerOutput& out) {
  GovernorSettings g = gIn;
  const double radius = g.robotRadius_m + g.margin_m;
  // Stop relative to what the camera can see: an obstacle at (or nearer than)
  // the nearest visible floor always stops the robot, whatever the setting.
  const double nearestSeen_m = nearestVisibleFloorAhead(*in.ground, g.robotRadius_m);
  g.stopClearance_m = std::max(g.stopClearance_m, nearestSeen_m - radius + 0.02);
  g.resumeClearance_m = std::max(g.resumeClearance_m, g.stopClearance_m + 0.1);
  g.slowClearance_m = std::max(g.slowClearance_m, g.stopClearance_m + 0.1);
  const Twist want = out.desired;
  const double t = in.robot.t_s;
  const Twist straight{1.0, 0.0};
  out.freerSide = freerSide(world_, radius, want.w_radps);
  const double sStraight = world_.sweep(straight, radius, g.lookahead_m);
  const bool knownStraight = world_.knownFreeFraction(straight, g.robotRadius_m, g.knownAhead_m) >= g.minKnownFraction;
  if (rotateDir_ != 0 && in.robot.odomPose) {
    if (rotateLastTheta_)
      rotateTurned_rad_ += std::abs(std::remainder(in.robot.odomPose->theta_rad - *rotateLastTheta_, 2 * M_PI));
    rotateLastTheta_ = in.robot.odomPose->theta_rad;
  }
  // A full turn without a heading clear by the resume margin: the evidence all
  // around is contradictory (a floor pattern taken for obstacles, say), and
  // spinning on will not change it. Explore instead: take the first heading the
  // footprint can move along at all, slowly (the slow-down law still holds).
  const bool exhausted = rotateTurned_rad_ > 2 * M_PI;
  if (exhausted) memory_->releaseOldBumps(t, g.memory_s);
  const double resume = exhausted ? g.stopClearance_m + kExploreMargin_m : g.resumeClearance_m;
  if (rotateDir_ != 0) {
    // Committed: keep turning the same way until the way ahead is clear with margin.
    const bool creep = rotateTurned_rad_ > 4 * M_PI && sStraight >= kCreepMinFree_m && knownStraight;
    if ((sStraight >= resume && knownStraight) || creep) {
      lastRotateDir_ = rotateDir_;
      rotateDir_ = 0;
      lastRotateEnd_s_ = t;
      rotateTurned_rad_ = 0;
      rotateLastTheta_.reset();
      if (creep && sStraight < resume) {
        creepLeft_m_ = kCreepDistance_m;
        creepLast_.reset();
      }
    }
  }
  if (creepLeft_m_ > 0 && rotateDir_ == 0) {
    if (in.robot.odomPose) {
      if (creepLast_)
        creepLeft_m_ -= std::hypot(in.robot.odomPose->x_m - creepLast_->x_m, in.robot.odomPose->y_m - creepLast_->y_m);
      creepLast_ = in.robot.odomPose;
    }
    if (creepLeft_m_ > 0 && sStraight >= kCreepMinFree_m && !in.robot.bumped) {
      out.clearAhead_m = sStraight;
      out.command = {kCreep_mps, 0.0};
      out.state = "creeping (every heading shut)";
      return;
    }
    creepLeft_m_ = 0;  // crept its distance, or something came within reach: look round again
  }
  if (rotateDir_ == 0 && want.v_mps > 0) {
    const double s = world_.sweep(want, radius, g.lookahead_m);
    const bool known = world_.knownFreeFraction(want, g.robotRadius_m, g.knownAhead_m) >= g.minKnownFraction;
    out.clearAhead_m = s;
    if (s >= g.stopClearance_m && known) {
      const double v = governedSpeed(world_, want, s, radius, nearestSeen_m, g);
      out.command = {v, want.w_radps};
      out.state = v < want.v_mps ? "slowing" : "cruise";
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
  const std::string kind = p.get(kPlannerKind);
  if (!planner_ || kind != kind_) {
    const PlannerInfo* info = findPlanner(kind);
    if (!info) info = &plannerRegistry().front();
    planner_ = info->make();
    kind_ = kind;
    rotateDir_ = 0;
    rotateTurned_rad_ = 0;
    rotateLastTheta_.reset();
    creepLeft_m_ = 0;
  }
  out.planner = kind_;
  if (!in.map || !in.contacts || !in.intensity || !in.ground) {
    out.state = "no input";
    return out;
  }
  const GovernorSettings g = GovernorSettings::fromParams(p);
  buildWorld(in, g);
  out.force = ForceField::resultant(*in.intensity, *in.ground, p);  // every planner shows Clarke's force
  // "Nearest" as the user sees it: the nearest floor contact of the filtered
  // mask, not a speck of raw intensity (a grout pixel at the image bottom made
  // it read 0.25 m with every obstacle beyond 1 m).
  double nearest = 0;
  for (const FloorContact& c : *in.contacts)
    if (c.hit && std::isfinite(c.range_m()) && (nearest == 0 || c.range_m() < nearest)) nearest = c.range_m();
  out.force.nearestObstacle_m = nearest;
  planner_->plan(in, world_, p, out);
  govern(in, g, out);
  return out;
}

}  // namespace sightline
