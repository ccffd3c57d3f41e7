#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "sightline/sim/simulation.hpp"

using namespace sightline;
using namespace sightline::sim;

TEST(Simulation, renderFrame_carriesSimTime_incrementingSeq_andTheOdometryPose) {
  Simulation sim(*builtinScenario("arena"), 3);
  sim.setCommand({0.3, 0.4});
  for (int i = 0; i < 100; ++i) sim.step(0.02);
  RenderOutput gt;
  const Frame a = sim.renderFrame(&gt);
  const Frame b = sim.renderFrame();
  EXPECT_EQ(b.seq, a.seq + 1);
  EXPECT_NEAR(a.t_s, 2.0, 1e-9);
  ASSERT_TRUE(a.odomPose.has_value());
  EXPECT_EQ(*a.odomPose, sim.odometry().pose);
  EXPECT_NE(*a.odomPose, sim.truePose());  // never the true pose
  EXPECT_EQ(a.image.type(), CV_8UC3);
  EXPECT_EQ(a.image.cols, sim.camera().width);
  EXPECT_EQ(cv::norm(a.image, gt.image, cv::NORM_INF), 0.0);  // ground truth belongs to this frame
  EXPECT_EQ(gt.label.size(), a.image.size());
  EXPECT_GT(cv::norm(a.image, b.image, cv::NORM_INF), 0.0);  // fresh sensor noise each frame
}

TEST(Simulation, collisions_areReportedThroughTheWrapper) {
  Scenario s = *builtinScenario("wall-close");
  Simulation sim(s);
  sim.setCommand({0.3, 0.0});
  for (int i = 0; i < 100; ++i) sim.step(0.02);
  EXPECT_EQ(sim.collisions(), 1);
  EXPECT_TRUE(sim.inCollision());
  EXPECT_NEAR(sim.time_s(), 2.0, 1e-9);
}

TEST(Simulation, steppingAndRendering_onTwoThreads_staysConsistent) {
  Simulation sim(*builtinScenario("corridor"));
  sim.setCommand({0.2, 0.1});
  std::atomic<bool> done{false};
  std::thread physics([&] {
    for (int i = 0; i < 200; ++i) sim.step(0.01);
    done = true;
  });
  std::uint64_t last = 0;
  int frames = 0;
  while (!done || frames < 2) {
    const Frame f = sim.renderFrame();
    if (frames > 0) {
      EXPECT_EQ(f.seq, last + 1);
    }
    last = f.seq;
    ++frames;
  }
  physics.join();
  EXPECT_NEAR(sim.time_s(), 2.0, 1e-9);
  sim.resetOdometry();
  EXPECT_EQ(sim.odometry().pose, sim.truePose());
}

// Frames of a robot standing still reuse its noise-free image (only the noise is
// redone): each must still be the frame a fresh render gives, and moving again
// (or a mover moving) must not show a stale view.
TEST(Simulation, standingStill_framesEqualFreshRenders_andMovingInvalidatesThem) {
  for (const char* name : {"corridor", "walker"}) {
    Simulation sim(*builtinScenario(name), 5);
    Renderer fresh(sim.scenario().world, sim.camera());
    auto expectFresh = [&](const Frame& f, const std::string& what) {
      cv::Mat3b ref;
      fresh.renderImage(sim.truePose(), ref, 5 * 1000003ull + f.seq, sim.moverPoses());
      EXPECT_EQ(cv::norm(f.image, ref, cv::NORM_INF), 0.0) << name << ": " << what << " frame " << f.seq;
    };
    for (int k = 0; k < 3; ++k) expectFresh(sim.renderFrame(), "still");
    sim.setCommand({0.3, 0.2});
    sim.step(0.05);
    expectFresh(sim.renderFrame(), "moved");
    sim.setCommand({0.0, 0.0});
    for (int k = 0; k < 40; ++k) sim.step(0.01);  // come to rest (the walker keeps walking)
    for (int k = 0; k < 3; ++k) expectFresh(sim.renderFrame(), "at rest again");
  }
}
