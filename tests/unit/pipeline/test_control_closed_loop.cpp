// Closed loop in the simulator, in simulated time with no sleeping: camera →
// pipeline (perception, local map, planner) → control loop (arbiter, bump
// recovery) → DirectSimLink → simulated robot. Short runs at 320x240 to keep
// CI fast; the long figures come from `sightline-cli run`.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>

#include "sightline/pipeline/control_loop.hpp"
#include "sightline/pipeline/pipeline.hpp"
#include "sightline/sim/direct_link.hpp"
#include "sightline/sim/simulation.hpp"

using namespace sightline;

namespace {

struct RunStats {
  int collisions = 0;
  double distance_m = 0, time_s = 0, contact_s = 0;
  int turnFlips = 0;     // sign changes of w while standing still (rotating on the spot)
  double maxSpeed = 0;
  double meanSpeed() const { return time_s > 0 ? distance_m / time_s : 0; }
};

class SimLoop {
 public:
  explicit SimLoop(const std::string& scenario, const Pose2D* start = nullptr, std::uint64_t seed = 1) {
    sim::Scenario sc = *sim::builtinScenario(scenario);
    const CameraModel full = sc.camera;
    CameraModel small = CameraModel::withFov(320, 240, 70.0, full.mount);
    small.dist = full.dist;
    sc.camera = small;
    if (start) sc.start = *start;
    sim_ = std::make_shared<sim::Simulation>(sc, seed);
    pipeline_ = std::make_unique<Pipeline>(small);
    link_ = std::make_shared<sim::DirectSimLink>(sim_);
    std::string err;
    EXPECT_TRUE(link_->connect(err)) << err;
    control_.setLink(link_);
    params = ParamValues(&builtinParamTable());
  }

  // Runs for `seconds` of simulated time. `op` (if set) gives the operator's
  // command at each control tick (20 Hz). Frames at 10 Hz, physics at 100 Hz.
  RunStats run(double seconds, DriveMode mode, const std::function<Twist(double)>& op = {}) {
    control_.setMode(mode);
    RunStats st;
    const int c0 = sim_->collisions();
    Pose2D last = sim_->truePose();
    int lastTurn = 0;
    const double t0 = sim_->time_s();
    for (int step = 0; sim_->time_s() - t0 < seconds; ++step) {
      const double t = sim_->time_s();
      if (step % 10 == 0) {
        const Frame f = sim_->renderFrame();
        std::string err;
        auto r = pipeline_->process(f, params, &err);
        EXPECT_TRUE(r) << err;
        if (r) {
          control_.perceptionResult(*r);
          lastResult = r;
        }
      }
      if (step % 5 == 0) {
        if (op) control_.operatorCommand(op(t), t);
        const ArbiterOutput out = control_.tick(t);
        if (std::abs(out.command.v_mps) < 1e-3 && std::abs(out.command.w_radps) > 0.05) {
          const int d = out.command.w_radps > 0 ? 1 : -1;
          if (lastTurn != 0 && d != lastTurn) ++st.turnFlips;
          lastTurn = d;
        } else if (std::abs(out.command.v_mps) > 0.05) {
          lastTurn = 0;  // drove on: a later turn is a new decision
        }
      }
      sim_->step(0.01);
      const Pose2D p = sim_->truePose();
      st.distance_m += std::hypot(p.x_m - last.x_m, p.y_m - last.y_m);
      st.maxSpeed = std::max(st.maxSpeed, sim_->odometry().twist.v_mps);
      if (sim_->inCollision()) st.contact_s += 0.01;
      last = p;
    }
    st.time_s = sim_->time_s() - t0;
    st.collisions = sim_->collisions() - c0;
    return st;
  }

  ParamValues params;
  FrameResultPtr lastResult;
  sim::Simulation& sim() { return *sim_; }
  ControlLoop& control() { return control_; }

 private:
  std::shared_ptr<sim::Simulation> sim_;
  std::unique_ptr<Pipeline> pipeline_;
  std::shared_ptr<sim::DirectSimLink> link_;
  ControlLoop control_;
};

}  // namespace

TEST(ClosedLoop, autonomousCorridor_defaultPlanner_noCollisionAndCruises) {
  SimLoop loop("corridor");
  const RunStats st = loop.run(40.0, DriveMode::Autonomous);
  EXPECT_EQ(st.collisions, 0);
  EXPECT_GT(st.distance_m, 4.0);
  EXPECT_GT(st.maxSpeed, 0.3);
  EXPECT_LE(st.turnFlips, 2);
  std::cout << "corridor force_field: " << st.distance_m << " m in " << st.time_s << " s, mean "
            << st.meanSpeed() << " m/s, flips " << st.turnFlips << "\n";
}

TEST(ClosedLoop, autonomousEachPlanner_arena_noCollision) {
  for (const char* kind : {"force_field", "gap_waypoint", "polar_histogram"}) {
    SimLoop loop("arena");
    ASSERT_EQ(loop.params.setFromString("planner.kind", kind), "");
    const RunStats st = loop.run(30.0, DriveMode::Autonomous);
    EXPECT_EQ(st.collisions, 0) << kind;
    EXPECT_GT(st.distance_m, 2.0) << kind;
    EXPECT_LE(st.turnFlips, 3) << kind;
    // Ten times the i-Rat's 31 mm/s is the aim in open space; the arena is cluttered, so a little less.
    if (std::string(kind) == "force_field") {
      EXPECT_GT(st.meanSpeed(), 0.25);
    }
    ASSERT_TRUE(loop.lastResult);
    EXPECT_EQ(loop.lastResult->planner.planner, kind);
    std::cout << "arena " << kind << ": " << st.distance_m << " m, mean " << st.meanSpeed() << " m/s, flips "
              << st.turnFlips << ", contact " << st.contact_s << " s\n";
  }
}

TEST(ClosedLoop, autonomousWallClose_doesNotPushIntoTheWall_norSwingsOnTheSpot) {
  // The low wall fills the bottom of the image at the start (the colour model's
  // safe region): the robot must not drive into it, nor turn back and forth.
  SimLoop loop("wall-close");
  const RunStats st = loop.run(20.0, DriveMode::Autonomous);
  EXPECT_LE(st.collisions, 1);
  EXPECT_LT(st.contact_s, 0.5);
  EXPECT_LE(st.turnFlips, 1);
}

TEST(ClosedLoop, assistedOperatorHoldingForward_towardObstacles_neverCollides) {
  // From several poses the operator holds "forward" (0.4 m/s) for 12 s.
  const struct {
    const char* scenario;
    Pose2D start;
  } cases[] = {
      {"corridor", {0.0, 0.0, 0.0}},     {"corridor", {0.5, 0.3, 0.6}},   {"corridor", {2.0, 0.0, -0.3}},
      {"arena", {-1.4, 0.0, 0.0}},       {"arena", {-0.5, -0.3, 0.4}},    {"office", {0.0, 0.0, 0.0}},
      {"office", {0.0, 0.5, 0.3}},       {"wall-close", {-0.5, 0.3, 0.2}},
  };
  for (const auto& c : cases) {
    SimLoop loop(c.scenario, &c.start);
    const RunStats st = loop.run(12.0, DriveMode::Assisted, [](double) { return Twist{0.4, 0.0}; });
    EXPECT_EQ(st.collisions, 0) << c.scenario << " from " << c.start.x_m << "," << c.start.y_m;
  }
}

TEST(ClosedLoop, assistedStartingAgainstAnUnseenWall_touchesOnceAndDoesNotPushOn) {
  // wall-close: a low wall 9 cm ahead of the footprint, under the camera's view.
  SimLoop loop("wall-close");
  const RunStats st = loop.run(8.0, DriveMode::Assisted, [](double) { return Twist{0.3, 0.0}; });
  EXPECT_LE(st.collisions, 1);
  EXPECT_LT(st.contact_s, 0.5);
}

TEST(ClosedLoop, assistedOnTheDefaultCorridor_noFalseBrakingOnTheTiles) {
  // Straight down the middle of the corridor the first obstacle in the way is
  // the cylinder at x = 4.6 (y = 0.15); the boxes and ball are off the path.
  const Pose2D start{0.0, 0.0, 0.0};
  SimLoop loop("corridor", &start);
  const RunStats st = loop.run(12.0, DriveMode::Assisted, [](double) { return Twist{0.35, 0.0}; });
  EXPECT_EQ(st.collisions, 0);
  EXPECT_GT(loop.sim().truePose().x_m, 3.0) << "braked for nothing";
}

TEST(ClosedLoop, estopReleasedWithForwardHeld_doesNotDriveOff) {
  SimLoop loop("arena");
  loop.run(1.0, DriveMode::Manual, [](double) { return Twist{0.3, 0.0}; });
  loop.control().engageEstop();
  loop.run(1.0, DriveMode::Manual, [](double) { return Twist{0.3, 0.0}; });
  EXPECT_EQ(loop.control().releaseEstop(), EstopState::Rearming);
  const double x0 = loop.sim().truePose().x_m;
  loop.run(1.5, DriveMode::Manual, [](double) { return Twist{0.3, 0.0}; });
  EXPECT_NEAR(loop.sim().truePose().x_m, x0, 0.01);
  loop.run(0.2, DriveMode::Manual, [](double) { return Twist{}; });  // let go
  loop.run(1.0, DriveMode::Manual, [](double) { return Twist{0.3, 0.0}; });
  EXPECT_GT(loop.sim().truePose().x_m, x0 + 0.1);
}

namespace {
// A link whose bump flag the test sets; it records what was sent.
struct BumpLink : RobotLink {
  bool connect(std::string&) override { return true; }
  void disconnect() override {}
  void sendVelocity(const Twist& t) override { sent.push_back(t); }
  std::optional<Odometry> latestOdometry() const override { return std::nullopt; }
  RobotStatus status() const override {
    RobotStatus s;
    s.state = LinkState::Connected;
    s.connectEpoch = 1;
    s.bumped = bumped;
    return s;
  }
  bool bumped = false;
  std::vector<Twist> sent;
};
}  // namespace

TEST(ClosedLoop, bumpFlagOverTheLink_autonomousBacksOffTurnsAwayThenResumes) {
  auto link = std::make_shared<BumpLink>();
  ControlLoop loop;
  loop.setLink(link);
  loop.setMode(DriveMode::Autonomous);
  FrameResult r;
  r.plannerCommand = {0.3, 0.0};
  r.planner.freerSide = -1;  // the map is freer on the right
  double t = 100.0;
  auto feed = [&] {
    r.frame.t_s = t;
    loop.perceptionResult(r);
  };
  feed();
  EXPECT_EQ(loop.tick(t).command, (Twist{0.3, 0.0}));
  link->bumped = true;  // pushed into something it did not see
  bool backed = false, turnedRight = false;
  for (int i = 0; i < 20; ++i) {
    t += 0.05;
    feed();
    const Twist c = loop.tick(t).command;
    if (i == 2) link->bumped = false;  // backing off freed it
    EXPECT_LE(c.v_mps, 0.0) << i;  // never pushes on
    backed |= c.v_mps < 0;
    turnedRight |= c.v_mps == 0 && c.w_radps < 0;
  }
  EXPECT_TRUE(backed);
  EXPECT_TRUE(turnedRight);
  EXPECT_EQ(loop.recoveries(), 1);
  for (int i = 0; i < 40 && loop.recoveryPhase() != BumpRecovery::Phase::Idle; ++i) {
    t += 0.05;
    feed();
    loop.tick(t);
  }
  t += 0.05;
  feed();
  EXPECT_EQ(loop.tick(t).command, (Twist{0.3, 0.0}));  // control back to the planner
}

TEST(ClosedLoop, bumpInAssisted_noForwardWhileInContact) {
  auto link = std::make_shared<BumpLink>();
  ControlLoop loop;
  loop.setLink(link);
  loop.setMode(DriveMode::Assisted);
  FrameResult r;
  r.frame.t_s = 10.0;
  loop.perceptionResult(r);
  loop.operatorCommand({0.3, 0.2}, 10.0);
  link->bumped = true;
  const Twist c = loop.tick(10.0).command;
  EXPECT_EQ(c.v_mps, 0.0);
  EXPECT_DOUBLE_EQ(c.w_radps, 0.2);
  loop.operatorCommand({-0.2, 0.0}, 10.05);
  EXPECT_DOUBLE_EQ(loop.tick(10.05).command.v_mps, -0.2);  // backing away is the operator's
}
