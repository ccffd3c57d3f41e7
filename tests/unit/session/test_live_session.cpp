// The Qt-free live session: building from options, stepped simulated time,
// threaded start/stop with observers, errors surfaced to observers.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "support/wait.hpp"
#include "sightline/session/live_session.hpp"
#include "sightline/sim/sim_frame_source.hpp"
#include "sightline/sim/simulation.hpp"

using namespace sightline;
using namespace sightline::session;

namespace {
using sightline::test::waitFor;

SessionOptions steppedOptions(std::uint64_t seed = 1) {
  SessionOptions o;
  o.scenario = "corridor";
  o.stepped = true;
  o.simLink = "direct";
  o.width = 160;
  o.height = 120;
  o.seed = seed;
  return o;
}


}  // namespace

TEST(LiveSession, badOptions_areRefusedWithAMessageNamingTheProblem) {
  std::string err;
  SessionOptions o;
  o.simLink = "pigeon";
  EXPECT_FALSE(LiveSession::create(o, err));
  EXPECT_NE(err.find("pigeon"), std::string::npos) << err;
  o = SessionOptions{};
  o.scenario = "no-such-scenario";
  EXPECT_FALSE(LiveSession::create(o, err));
  EXPECT_NE(err.find("no-such-scenario"), std::string::npos) << err;
  o = steppedOptions();
  o.source = "camera:0";
  EXPECT_FALSE(LiveSession::create(o, err));
  EXPECT_NE(err.find("stepped"), std::string::npos) << err;
  o = steppedOptions();
  o.width = 10;
  EXPECT_FALSE(LiveSession::create(o, err));
  EXPECT_NE(err.find("camera size"), std::string::npos) << err;
  o = steppedOptions();
  o.assignments = {"no.such.key=1"};
  EXPECT_FALSE(LiveSession::create(o, err));
  EXPECT_NE(err.find("no.such.key"), std::string::npos) << err;
}

TEST(LiveSession, stepped_advancesSimulatedTimeByControlPeriods_andRunsFramesAtTheCameraRate) {
  std::string err;
  auto s = LiveSession::create(steppedOptions(), err);
  ASSERT_TRUE(s) << err;
  EXPECT_TRUE(s->stepped());
  EXPECT_EQ(s->worker(), nullptr);
  EXPECT_EQ(s->camera().width, 160);
  int results = 0;
  s->addResultObserver([&](const FrameResultPtr&) { ++results; });
  s->control().setMode(DriveMode::Autonomous);
  int frames = 0;
  StepReport rep;
  for (int k = 0; k < 40; ++k) {  // 2 simulated seconds
    rep = s->stepControlPeriod();
    EXPECT_NEAR(rep.t_s, 0.05 * k, 1e-9);
    frames += rep.frames;
  }
  EXPECT_EQ(frames, 59);  // frames at 0, 1/30, ... <= 1.95 s
  EXPECT_EQ(results, frames);
  EXPECT_EQ(s->processedCount(), static_cast<std::uint64_t>(frames));
  ASSERT_TRUE(rep.latest);
  EXPECT_EQ(rep.latest->frame.image.cols, 160);
  const SessionStatus st = s->status();
  EXPECT_TRUE(st.simulated);
  EXPECT_NEAR(st.simTime_s, 1.95, 1e-6);
  EXPECT_EQ(st.mode, DriveMode::Autonomous);
  EXPECT_EQ(st.linkDescription, "in-process simulator");
  // Autonomous: the planner's commands reach the simulated robot, which moves
  // (at 160x120 it may first turn or back off: the safety layer holds it while
  // the way ahead is unknown).
  const Pose2D start = s->simulation()->scenario().start;
  for (int k = 0; k < 40; ++k) s->stepControlPeriod();
  const Pose2D now = s->simulation()->truePose();
  EXPECT_GT(std::hypot(now.x_m - start.x_m, now.y_m - start.y_m), 0.05);
}

TEST(LiveSession, stepped_isDeterministicForASeed) {
  auto poseAfter = [](std::uint64_t seed) {
    std::string err;
    auto s = LiveSession::create(steppedOptions(seed), err);
    EXPECT_TRUE(s) << err;
    s->control().setMode(DriveMode::Autonomous);
    for (int k = 0; k < 30; ++k) s->stepControlPeriod();
    return std::make_pair(s->simulation()->truePose(), s->simulation()->odometry().pose);
  };
  const auto a = poseAfter(7), b = poseAfter(7), c = poseAfter(8);
  EXPECT_EQ(a.first.x_m, b.first.x_m);
  EXPECT_EQ(a.first.y_m, b.first.y_m);
  EXPECT_EQ(a.first.theta_rad, b.first.theta_rad);
  EXPECT_EQ(a.second.x_m, b.second.x_m);
  EXPECT_NE(a.second.x_m, c.second.x_m);  // another seed: other odometry noise
}

TEST(LiveSession, threaded_publishesResultsAndStatus_andStopsPromptly) {
  SessionOptions o;
  o.scenario = "corridor";
  o.simLink = "direct";
  o.width = 160;
  o.height = 120;
  std::string err;
  auto s = LiveSession::create(o, err);
  ASSERT_TRUE(s) << err;
  EXPECT_THROW(s->stepControlPeriod(), std::logic_error);
  std::atomic<int> results{0}, statuses{0};
  s->addResultObserver([&](const FrameResultPtr& r) {
    if (r) ++results;
  });
  const int statusId = s->addStatusObserver([&](const SessionStatus& st) {
    if (st.simulated) ++statuses;
  });
  s->start();
  EXPECT_TRUE(s->running());
  EXPECT_TRUE(waitFor([&] { return results >= 3 && statuses >= 2; }, 20.0));
  s->removeObserver(statusId);
  EXPECT_TRUE(s->latestResult());
  EXPECT_EQ(s->worker()->params(), s->initialParams());
  const double t0 = monotonicSeconds();
  s->stop();
  EXPECT_LT(monotonicSeconds() - t0, 2.0);
  EXPECT_FALSE(s->running());
}

TEST(LiveSession, aFailingPipeline_isReportedToEventObservers) {
  // Frames of 64x48 against a 640x480 camera: every frame is refused by the pipeline.
  const auto dir = std::filesystem::temp_directory_path() / "sightline_session_small_frames";
  std::filesystem::create_directories(dir);
  for (int i = 0; i < 3; ++i)
    cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(90)));
  SessionOptions o;
  o.source = dir.string();
  std::string err;
  auto s = LiveSession::create(o, err);
  ASSERT_TRUE(s) << err;
  EXPECT_EQ(s->simulation(), nullptr);
  std::mutex m;
  std::vector<SessionEvent> events;
  s->addEventObserver([&](const SessionEvent& e) {
    std::lock_guard lk(m);
    events.push_back(e);
  });
  s->start();
  auto has = [&](SessionEventKind k) {
    std::lock_guard lk(m);
    for (const auto& e : events)
      if (e.kind == k && !e.message.empty()) return true;
    return false;
  };
  EXPECT_TRUE(waitFor([&] { return has(SessionEventKind::WorkerError) && has(SessionEventKind::SourceEnded); }, 10));
  EXPECT_FALSE(s->status().workerError.empty());
  s->stop();
  std::filesystem::remove_all(dir);
}

TEST(SimFrameSource, simSpec_opensTheScenario_otherSpecsAreRefused) {
  std::string err;
  auto src = sim::openSimulatorSpec("sim:corridor", err);
  ASSERT_TRUE(src) << err;
  EXPECT_TRUE(src->isLive());
  ASSERT_TRUE(src->camera());
  const auto f = src->next(err);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->image.cols, src->camera()->width);
  EXPECT_FALSE(sim::openSimulatorSpec("corridor", err));
  EXPECT_NE(err.find("sim:NAME"), std::string::npos);
  EXPECT_FALSE(sim::openSimulatorSpec("sim:nowhere", err));
  EXPECT_NE(err.find("nowhere"), std::string::npos);
}
