// Each planner on situations it must pass, on hand-made local maps (the
// closed loop in the simulator is in tests/unit/pipeline/test_control_closed_loop.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "sightline/control/planner.hpp"

using namespace sightline;

namespace {

struct Scene {
  ParamTable table{controlParams()};
  ParamValues p{&table};
  AnalyticGroundModel ground{[] {
    Mount m;
    m.height_m = 0.2;
    m.pitch_deg = 25;
    return CameraModel::withFov(160, 120, 70.0, m);
  }()};
  cv::Mat1f intensity = cv::Mat1f(120, 160, 0.0f);  // not braces: those pick the initializer_list (a 3x1 matrix)
  std::vector<FloorContact> contacts;
  OccupancyGrid grid{4.0, 0.02};
  std::optional<Pose2D> pose;
  double t_s = 0;

  Scene() {
    // Everything the camera would have seen ahead (and what the robot drove over) is free floor.
    fillFree(-0.4, 2.0, -1.6, 1.6);
  }
  void setKind(const std::string& k) { EXPECT_EQ(p.setFromString("planner.kind", k), ""); }
  void fill(double x0, double x1, double y0, double y1, OccupancyGrid::Cell c) {
    for (double x = x0; x <= x1; x += 0.01)
      for (double y = y0; y <= y1; y += 0.01) {
        int r, col;
        if (grid.cellOf(x, y, r, col)) grid.cells()(r, col) = c;
      }
  }
  void fillFree(double x0, double x1, double y0, double y1) { fill(x0, x1, y0, y1, OccupancyGrid::Free); }
  void wall(double x0, double x1, double y0, double y1) { fill(x0, x1, y0, y1, OccupancyGrid::Occupied); }
  PlannerInput input() const {
    PlannerInput in;
    in.contacts = &contacts;
    in.intensity = &intensity;
    in.ground = &ground;
    in.map = &grid;
    in.robot.odomPose = pose;
    in.robot.t_s = t_s;
    return in;
  }
};

const char* kAll[] = {"force_field", "gap_waypoint", "polar_histogram"};

}  // namespace

TEST(Planners, registryListsAllThree_andKindIsATableChoice) {
  ASSERT_EQ(plannerRegistry().size(), 3u);
  Scene s;
  const ParamSpec* k = s.table.find("planner.kind");
  ASSERT_TRUE(k);
  EXPECT_EQ(k->type, ParamType::Choice);
  EXPECT_EQ(k->choices, (std::vector<std::string>{"force_field", "gap_waypoint", "polar_histogram"}));
  EXPECT_EQ(s.p.getChoice("planner.kind"), "force_field");  // the default
  EXPECT_TRUE(s.table.find("gap.wall_distance_m"));
  EXPECT_TRUE(s.table.find("polar.radius_m"));
  EXPECT_NE(s.p.setFromString("planner.kind", "bogus"), "");
  // Old presets' keys still load into the moved parameters.
  ParamTable t{controlParams()};
  addControlRenames(t);
  ParamValues v(&t);
  EXPECT_EQ(v.set("force.stop_distance_m", 0.2), "");
  EXPECT_DOUBLE_EQ(v.get("planner.stop_clearance_m"), 0.2);
}

TEST(Planners, openFloor_everyPlannerDrivesAtCruiseSpeed) {
  for (const char* kind : kAll) {
    Scene s;
    s.setKind(kind);
    PlannerHost host;
    const PlannerOutput o = host.step(s.input(), s.p);
    EXPECT_EQ(o.planner, kind);
    EXPECT_GE(o.command.v_mps, 0.3) << kind << " " << o.state;
    EXPECT_LT(std::abs(o.command.w_radps), 0.3) << kind;
  }
}

TEST(Planners, wallAhead_everyPlannerTurnsWithoutForwardMotion) {
  for (const char* kind : kAll) {
    Scene s;
    s.setKind(kind);
    s.wall(0.22, 0.26, -1.6, 1.6);  // a wall across the whole way, 6 cm beyond the footprint
    PlannerHost host;
    const PlannerOutput o = host.step(s.input(), s.p);
    EXPECT_LE(o.command.v_mps, 0.0) << kind << " " << o.state;
    EXPECT_GT(std::abs(o.command.w_radps), 0.3) << kind << " " << o.state;
  }
}

TEST(Planners, obstacleOnlyInTheMap_blindZone_isAvoided) {
  // Nothing in the current image (intensity 0, no contacts), but the map holds a
  // box that went under the camera's view, just ahead of the footprint.
  for (const char* kind : kAll) {
    Scene s;
    s.setKind(kind);
    s.wall(0.16, 0.22, -0.10, 0.10);
    PlannerHost host;
    const PlannerOutput o = host.step(s.input(), s.p);
    EXPECT_LE(o.command.v_mps, 0.0) << kind << " " << o.state;
    EXPECT_NE(o.command.w_radps, 0.0) << kind;
  }
}

TEST(Planners, floorSeenFreeOnlyNearby_slowsToWhatCanStopBeforeTheUnseen) {
  // No obstacle anywhere, but beyond 0.25 m the map has never seen the floor:
  // the footprint (front at 0.16 m with the margin) must be able to stop before
  // it reaches the unseen part, so no planner cruises into it.
  for (const char* kind : kAll) {
    Scene seen, unseen;
    seen.setKind(kind);
    unseen.setKind(kind);
    unseen.fill(0.25, 2.0, -1.6, 1.6, OccupancyGrid::Unknown);
    PlannerHost a, b;
    const PlannerOutput os = a.step(seen.input(), seen.p), ou = b.step(unseen.input(), unseen.p);
    const double room = 0.25 + 0.02 - 0.16, decel = 0.8, latency = 0.1;  // defaults; one map cell of slack
    const double vMax = -decel * latency + std::sqrt(decel * decel * latency * latency + 2 * decel * room);
    EXPECT_GT(os.command.v_mps, ou.command.v_mps + 0.05) << kind << " " << os.state;
    EXPECT_LE(ou.command.v_mps, vMax + 1e-6) << kind << " " << ou.state;
    // The polar histogram may turn instead: its sectors need seen floor of their own.
    if (std::string(kind) != "polar_histogram") {
      EXPECT_GT(ou.command.v_mps, 0.0) << kind << " " << ou.state;
    }
  }
}

TEST(Planners, allUnknownAhead_noForwardMotion) {
  for (const char* kind : kAll) {
    Scene s;
    s.setKind(kind);
    s.grid.clear();  // the map knows nothing
    PlannerHost host;
    const PlannerOutput o = host.step(s.input(), s.p);
    EXPECT_LE(o.command.v_mps, 0.0) << kind << " " << o.state;
  }
}

TEST(GapWaypoint, obstacleAhead_choosesTheWiderGap_waypointInItsMiddle) {
  Scene s;
  s.setKind("gap_waypoint");
  // Corridor walls at y = +-0.9; a box ahead at x = 1.0 spanning y in [0.0, 0.4]:
  // the gap on the right (1.3 m... from y = 0 to -0.9) is wider than the left one (0.5 m).
  s.wall(-0.4, 2.0, 0.9, 0.94);
  s.wall(-0.4, 2.0, -0.94, -0.9);
  s.wall(1.0, 1.2, -0.02, 0.4);
  PlannerHost host;
  const PlannerOutput o = host.step(s.input(), s.p);
  ASSERT_TRUE(o.waypoint);
  int chosen = 0;
  for (const auto& g : o.gaps) chosen += g.chosen;
  EXPECT_EQ(chosen, 1);
  EXPECT_NEAR(o.waypoint->x_m, 1.0, 0.03);
  EXPECT_NEAR(o.waypoint->y_m, -0.46, 0.05);  // middle of [-0.9, -0.02]
  EXPECT_LT(o.command.w_radps, 0.0);           // turning right, toward it
  EXPECT_GT(o.command.v_mps, 0.1);
  // Mirror: the box on the right sends it left.
  Scene m;
  m.setKind("gap_waypoint");
  m.wall(-0.4, 2.0, 0.9, 0.94);
  m.wall(-0.4, 2.0, -0.94, -0.9);
  m.wall(1.0, 1.2, -0.4, 0.02);
  PlannerHost h2;
  const PlannerOutput o2 = h2.step(m.input(), m.p);
  ASSERT_TRUE(o2.waypoint);
  EXPECT_GT(o2.waypoint->y_m, 0.3);
}

TEST(GapWaypoint, gapsNarrowerThanTheRobot_areNotChosen) {
  Scene s;
  s.setKind("gap_waypoint");
  // A wall across at x = 0.8 with a 0.2 m slot (narrower than D_H = 0.32 m).
  s.wall(0.8, 0.84, 0.1, 1.6);
  s.wall(0.8, 0.84, -1.6, -0.1);
  PlannerHost host;
  const PlannerOutput o = host.step(s.input(), s.p);
  for (const auto& g : o.gaps) EXPECT_FALSE(g.chosen && g.width_m < 0.32);
  EXPECT_FALSE(o.waypoint && std::abs(o.waypoint->y_m) < 0.1);
}

TEST(GapWaypoint, nothingAhead_followsTheWallAtFiftyCentimetres) {
  Scene s;
  s.setKind("gap_waypoint");
  s.wall(-0.4, 2.0, 0.9, 0.94);  // a wall 0.9 m on the left, parallel
  PlannerHost host;
  PlannerOutput o = host.step(s.input(), s.p);
  EXPECT_NE(o.state.find("cruise"), std::string::npos);
  EXPECT_GT(o.desired.w_radps, 0.05);  // farther than d_w = 0.5 m: closes in on it
  Scene n;
  n.setKind("gap_waypoint");
  n.wall(-0.4, 2.0, 0.3, 0.34);  // nearer than d_w: moves away
  PlannerHost h2;
  o = h2.step(n.input(), n.p);
  EXPECT_LT(o.desired.w_radps, -0.05);
  Scene at;
  at.setKind("gap_waypoint");
  at.wall(-0.4, 2.0, 0.5, 0.54);  // at d_w: runs parallel
  PlannerHost h3;
  o = h3.step(at.input(), at.p);
  EXPECT_LT(std::abs(o.desired.w_radps), 0.15);
}

TEST(PolarHistogram, steersToTheCentreOfTheWidestFreeSector) {
  Scene s;
  s.setKind("polar_histogram");
  // Obstacles ahead and to the right within the 1.5 m ROI; free from ~+30 deg to +90 deg on the left.
  for (double b = -1.5; b <= 0.3; b += 0.05) s.wall(1.0 * std::cos(b), 1.0 * std::cos(b) + 0.03, 1.0 * std::sin(b), 1.0 * std::sin(b) + 0.03);
  PlannerHost host;
  const PlannerOutput o = host.step(s.input(), s.p);
  ASSERT_FALSE(o.sectors.empty());
  EXPECT_GT(o.heading_rad, 0.6);
  EXPECT_LT(o.heading_rad, 1.4);
  EXPECT_GT(o.command.w_radps, 0.0);
  // The sectors holding obstacles are forbidden, the target's sector free.
  for (const auto& sec : o.sectors) {
    const double c = 0.5 * (sec.from_rad + sec.to_rad);
    if (c < 0.0 && c > -1.2) {
      EXPECT_FALSE(sec.free) << c;
    }
    if (std::abs(c - o.heading_rad) < 0.05) {
      EXPECT_TRUE(sec.free);
    }
  }
}

TEST(Planners, emptyViewAfterANearWall_isNotTrusted) {
  // Frame 1: the map holds a wall 0.3 m ahead. Frame 2 (robot has not moved):
  // the wall was learned as floor, the map now says free. The memory keeps it.
  for (const char* kind : kAll) {
    Scene s;
    s.setKind(kind);
    s.pose = Pose2D{1.0, 2.0, 0.3};
    s.wall(0.22, 0.26, -1.6, 1.6);
    PlannerHost host;
    PlannerOutput o = host.step(s.input(), s.p);
    EXPECT_LE(o.command.v_mps, 0.0);
    s.fillFree(-0.4, 2.0, -1.6, 1.6);
    s.t_s = 0.5;
    o = host.step(s.input(), s.p);
    EXPECT_LE(o.command.v_mps, 0.0) << kind << " " << o.state;
    // Without the memory (a new host), the empty view alone would drive on.
    PlannerHost fresh;
    EXPECT_GT(fresh.step(s.input(), s.p).command.v_mps, 0.2) << kind;
  }
}

TEST(Planners, stopAndRotate_commitsToOneDirectionUntilClear) {
  // A wall ahead whose evidence flickers from side to side each frame (what made
  // the old law swing +-w on one spot): the turn direction never flips.
  for (const char* kind : kAll) {
    Scene base;
    base.setKind(kind);
    PlannerHost host;
    int dir = 0, flips = 0;
    for (int i = 0; i < 30; ++i) {
      Scene s;
      s.setKind(kind);
      s.wall(0.22, 0.26, -1.6, 1.6);
      if (i % 2) s.wall(0.22, 1.5, 0.4, 0.5);   // clutter appearing left ...
      else s.wall(0.22, 1.5, -0.5, -0.4);       // ... then right
      s.t_s = 0.1 * i;
      const PlannerOutput o = host.step(s.input(), s.p);
      ASSERT_LE(o.command.v_mps, 0.0) << kind << " frame " << i;
      const int d = o.command.w_radps > 0 ? 1 : o.command.w_radps < 0 ? -1 : 0;
      ASSERT_NE(d, 0) << kind;
      if (dir != 0 && d != dir) ++flips;
      dir = d;
    }
    EXPECT_EQ(flips, 0) << kind;
  }
}

TEST(Planners, bumpFlag_remembersAnObstacleAtTheFront) {
  Scene s;
  s.pose = Pose2D{0, 0, 0};
  PlannerInput in = s.input();
  in.robot.bumped = true;
  PlannerHost host;
  host.step(in, s.p);  // open floor, but the bumper says something is there
  in.robot.bumped = false;
  in.robot.t_s = 0.1;
  const PlannerOutput o = host.step(in, s.p);
  EXPECT_LE(o.command.v_mps, 0.0) << o.state;
}

// What the robot touched without seeing it (a thin grey chair leg on carpet)
// the camera will not see on the next approach either: the bump is kept by
// distance driven, long after the near-obstacle memory (planner.memory_s) has
// let go, and forgotten only once odometry has drifted too far to place it.
TEST(Planners, bump_isStillAvoidedLongAfterTheMemory_untilFarDriven) {
  Scene s;
  s.pose = Pose2D{0, 0, 0};
  PlannerInput in = s.input();
  in.robot.bumped = true;
  PlannerHost host;
  host.step(in, s.p);
  in.robot.bumped = false;
  // Back off 0.3 m and wait there well beyond memory_s (5 s), facing the bump.
  in.robot.odomPose = Pose2D{-0.3, 0, 0};
  for (double t = 0.1; t < 30.0; t += 0.5) {
    in.robot.t_s = t;
    host.step(in, s.p);
  }
  in.robot.t_s = 30.0;
  PlannerOutput o = host.step(in, s.p);
  EXPECT_LT(o.clearAhead_m, 0.4) << o.state;  // the bump, 0.45 m ahead less the footprint
  // Drive elsewhere for more than the bump's keeping distance, then come back.
  double t = 30.0;
  for (double x = -0.3; x < 12.0; x += 0.05) {
    in.robot.odomPose = Pose2D{0, 3.0 + x, M_PI / 2};
    in.robot.t_s = (t += 0.1);
    host.step(in, s.p);
  }
  in.robot.odomPose = Pose2D{-0.3, 0, 0};
  in.robot.t_s = t + 0.1;
  o = host.step(in, s.p);
  EXPECT_GT(o.clearAhead_m, 1.0) << o.state;  // forgotten: the open floor is free again
}

// Bumped on every side (the robot got under a chair whose legs it cannot see):
// the kept bumps close every way out. After a fruitless full turn the bumps
// older than the near-obstacle memory are let go and the robot drives on.
TEST(Planners, bumpsOnEverySide_doNotTrapTheRobot_afterAFullTurnTheOldOnesGo) {
  Scene s;
  PlannerInput in = s.input();
  PlannerHost host;
  double t = 0;
  for (double th : {0.0, M_PI / 2, M_PI, 3 * M_PI / 2}) {
    in.robot.odomPose = Pose2D{0, 0, th};
    in.robot.bumped = true;
    in.robot.t_s = (t += 0.1);
    host.step(in, s.p);
  }
  in.robot.bumped = false;
  double th = 0, drove = -1;
  for (int k = 0; k < 1200 && drove < 0; ++k) {  // a minute, turning as commanded
    in.robot.odomPose = Pose2D{0, 0, th};
    in.robot.t_s = (t += 0.05);
    const PlannerOutput o = host.step(in, s.p);
    th += o.command.w_radps * 0.05;
    if (o.command.v_mps > 0.01) drove = t;
  }
  ASSERT_GT(drove, 0) << "still turning on the spot after a minute";
  EXPECT_GT(drove - 0.1, s.p.get(DoubleParam{"planner.memory_s"}));  // not before the first bump's memory has passed
}

// The doorways run (issue 10): in a gap between a box and a wall whose foot
// was in the blind zone, a fruitless full turn let go of the bump on the wall,
// and the robot, turned round once, drove straight back into it — 21 times in
// an hour. The last contact's bump is kept: the first heading driven after the
// turn is not the one that touched.
TEST(Planners, afterAFruitlessFullTurn_theLastBumpIsKept_notDrivenIntoAgain) {
  // (polar_histogram is left out: inside this ring every sector of its ROI is
  // blocked and it turns on the spot back and forth, bump or no bump.)
  for (const char* kind : {"force_field", "gap_waypoint"}) {
    Scene s;
    s.setKind(kind);
    // A full turn slower than the near-obstacle memory, as with the bump
    // recovery's back-off and turn before it.
    ASSERT_EQ(s.p.setFromString("planner.rotate_speed_radps", "0.5"), "");
    // Closed all round 0.45 m out (a ring turns with the robot-centred map):
    // every heading has some free travel, none the resume margin.
    for (double x = -0.55; x <= 0.55; x += 0.01)
      for (double y = -0.55; y <= 0.55; y += 0.01) {
        const double r = std::hypot(x, y);
        int row, col;
        if (s.grid.cellOf(x, y, row, col))
          s.grid.cells()(row, col) = r >= 0.45 && r <= 0.5 ? OccupancyGrid::Occupied : OccupancyGrid::Free;
      }
    PlannerInput in = s.input();
    PlannerHost host;
    in.robot.odomPose = Pose2D{0.1, 0, 0};  // touched the unseen wall ahead ...
    in.robot.bumped = true;
    in.robot.t_s = 0.1;
    host.step(in, s.p);
    in.robot.bumped = false;
    double t = 0.1, th = 0;
    std::optional<double> droveAt;
    for (int k = 0; k < 1200 && !droveAt; ++k) {  // ... backed off 0.1 m, then a minute turning as commanded
      in.robot.odomPose = Pose2D{0, 0, th};
      in.robot.t_s = (t += 0.05);
      const PlannerOutput o = host.step(in, s.p);
      if (o.command.v_mps > 0.01) droveAt = th;
      th += o.command.w_radps * 0.05;
    }
    ASSERT_TRUE(droveAt) << kind << ": still turning on the spot after a minute";
    // Driving straight on at that heading, the footprint stays clear of where the bumper touched.
    const double r = s.p.get(DoubleParam{"planner.robot_radius_m"}), c = std::cos(*droveAt), sn = std::sin(*droveAt);
    for (double a = -0.5; a <= 0.51; a += 0.1) {
      const double px = 0.1 + (r + 0.01) * std::cos(a), py = (r + 0.01) * std::sin(a);  // on the bumper's arc
      const double along = px * c + py * sn, across = std::abs(-px * sn + py * c);
      EXPECT_FALSE(along > 0 && across < r) << kind << ": drove back into the bump, heading " << *droveAt;
    }
  }
}

TEST(Planners, nearObstacle_slowsDown) {
  Scene far, near;
  far.wall(1.6, 1.64, -1.6, 1.6);
  near.wall(0.35, 0.39, -1.6, 1.6);  // ~0.19 m of free travel: within the slow-down band
  PlannerHost a, b;
  const double vFar = a.step(far.input(), far.p).command.v_mps, vNear = b.step(near.input(), near.p).command.v_mps;
  EXPECT_GT(vFar, vNear + 0.1);
  EXPECT_GT(vNear, 0.0);
}

TEST(Planners, nearestShown_isTheNearestFloorContact_notASpeckOfIntensity) {
  Scene s;
  // A speck of raw intensity at the image bottom (a grout pixel the mask's
  // filters removed) and one obstacle contact 1.2 m ahead.
  s.intensity(119, 80) = 1.0f;
  FloorContact c;
  c.column = 80;
  c.point.x_m = 1.2;
  c.hit = true;
  s.contacts.push_back(c);
  FloorContact free;  // a column free to its end: no obstacle
  free.column = 40;
  free.point.x_m = 3.0;
  s.contacts.push_back(free);
  PlannerHost host;
  const PlannerOutput o = host.step(s.input(), s.p);
  EXPECT_NEAR(o.force.nearestObstacle_m, 1.2, 1e-9);
  s.contacts.clear();
  EXPECT_EQ(host.step(s.input(), s.p).force.nearestObstacle_m, 0.0) << "no contact: none";
}

TEST(Planners, stripeAlongAnImageColumn_isFlat_aPoleThereIsNot) {
  // Off the image centre a vertical is not an image column: at the left of this
  // 160-px view it leans outward going up (toward the nadir below the image,
  // downward). A floor stripe whose image runs straight up a column (grout
  // running away to the left) fills that column over any height; a pole
  // standing at its near end fills its own leaning image instead.
  for (const bool pole : {false, true}) {
    Scene s;
    EXPECT_EQ(s.p.setFromString("planner.min_obstacle_height_m", "0.06"), "");
    const RobotProjector project(s.ground.camera());
    // The map cell the contact put there, and its centre's pixel.
    const FloorPoint near = s.ground.floorAtPixel(16, 100);
    int r, c;
    ASSERT_TRUE(s.grid.cellOf(near.x_m, near.y_m, r, c));
    double x, y;
    s.grid.cellCentre(r, c, x, y);
    s.grid.cells()(r, c) = OccupancyGrid::Occupied;
    const auto px = project({x, y, 0.0});
    ASSERT_TRUE(px);
    const int u = static_cast<int>(std::lround(px->x())), v = static_cast<int>(std::lround(px->y()));
    ASSERT_TRUE(u >= 8 && u <= 24 && v >= 92 && v <= 108) << u << ", " << v << " for " << x << ", " << y;
    cv::Mat1b mask(120, 160, uchar(0));
    if (pole) {
      for (double z = 0; z <= 0.3; z += 0.002)
        if (const auto q = project({x, y, z})) {
          const int qu = static_cast<int>(std::lround(q->x())), qv = static_cast<int>(std::lround(q->y()));
          if (qu >= 1 && qu <= 158 && qv >= 0 && qv < 120) mask.row(qv).colRange(qu - 1, qu + 2).setTo(255);  // 3 px wide
        }
    } else {
      mask.colRange(u - 1, u + 2).rowRange(v - 50, v + 3).setTo(255);  // 3 px wide, straight up the column
    }
    PlannerHost host;
    PlannerInput in = s.input();
    in.obstacleMask = &mask;
    host.step(in, s.p);
    bool held = false;
    for (const FloorPoint& q : host.world().obstaclePoints()) held |= std::hypot(q.x_m - x, q.y_m - y) < 0.015;
    EXPECT_EQ(held, pole) << (pole ? "pole" : "stripe") << " at pixel " << u << ", " << v;
  }
}

// A floor pattern of flat blobs taken for obstacles all round (issue 10's
// random rooms on a dotted carpet): every heading has some free travel, none
// the stop clearance. After two fruitless full turns the robot creeps a short
// way at a crawl along a heading the footprint can move on, and looks round
// again from there; where even that room is missing it keeps turning.
namespace {
struct CreepOutcome {
  double turnedBeforeCreep_rad = -1, maxCreep_mps = 0, crept_m = 0;
  std::string firstState;  // the governor's state when the robot first moved
};
CreepOutcome creepInARing(const char* kind, double freeTravel_m) {
  Scene s;
  s.setKind(kind);
  const double inner = s.p.get(DoubleParam{"planner.robot_radius_m"}) + s.p.get(DoubleParam{"planner.margin_m"}) +
                       freeTravel_m;
  for (double x = -0.8; x <= 0.8; x += 0.01)
    for (double y = -0.8; y <= 0.8; y += 0.01) {
      const double r = std::hypot(x, y);
      int row, col;
      if (s.grid.cellOf(x, y, row, col))
        s.grid.cells()(row, col) = r >= inner && r <= inner + 0.05 ? OccupancyGrid::Occupied : OccupancyGrid::Free;
    }
  PlannerInput in = s.input();
  PlannerHost host;
  CreepOutcome out;
  double t = 0, th = 0, x = 0, turned = 0;
  for (int k = 0; k < 2400; ++k) {  // two minutes, moving as commanded (the ring stays round the robot)
    in.robot.odomPose = Pose2D{x, 0, th};
    in.robot.t_s = (t += 0.05);
    const PlannerOutput o = host.step(in, s.p);
    if (o.command.v_mps > 0.001 && out.turnedBeforeCreep_rad < 0) {
      out.turnedBeforeCreep_rad = turned;
      out.firstState = o.state;
    }
    if (o.state.rfind("creeping", 0) == 0) {
      out.maxCreep_mps = std::max(out.maxCreep_mps, o.command.v_mps);
      out.crept_m += o.command.v_mps * 0.05;
    }
    th += o.command.w_radps * 0.05;
    turned += std::abs(o.command.w_radps) * 0.05;
    x += o.command.v_mps * 0.05;
  }
  return out;
}
}  // namespace

TEST(Planners, everyHeadingShutWithinTheStopClearance_creepsAfterTwoFullTurns) {
  for (const char* kind : {"force_field", "gap_waypoint"}) {
    const CreepOutcome o = creepInARing(kind, 0.07);  // the stop clearance is 0.08
    ASSERT_GT(o.turnedBeforeCreep_rad, 0) << kind << ": never moved off the spot";
    EXPECT_GT(o.turnedBeforeCreep_rad, 4 * M_PI - 0.3) << kind << ": crept before two full turns";
    EXPECT_EQ(o.firstState.rfind("creeping", 0), 0u) << kind << ": first moved " << o.firstState;
    EXPECT_LE(o.maxCreep_mps, 0.08 + 1e-9) << kind;
    // It creeps its 0.15 m (then, nearer one side of the ring, the far side is clear).
    EXPECT_GT(o.crept_m, 0.14) << kind;
  }
}

TEST(Planners, noRoomEvenToCreep_keepsTurning) {
  for (const char* kind : {"force_field", "gap_waypoint"}) {
    const CreepOutcome o = creepInARing(kind, 0.03);
    EXPECT_LT(o.turnedBeforeCreep_rad, 0) << kind << ": moved toward a ring 3 cm from the footprint";
  }
}
