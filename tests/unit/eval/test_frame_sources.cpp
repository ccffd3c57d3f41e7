// The simulator's frame source lives in the sim module; the pipeline's
// openFrameSource refuses "sim:" specs instead of depending on the simulator.
#include <gtest/gtest.h>

#include "sightline/pipeline/frame_source.hpp"
#include "sightline/sim/sim_frame_source.hpp"
#include "sightline/sim/simulation.hpp"

using namespace sightline;

TEST(SimFrameSource, specOpensTheScenario_andFramesHaveItsCameraSize) {
  std::string err;
  auto src = sim::openSimulatorSpec("sim:corridor", err);
  ASSERT_TRUE(src) << err;
  EXPECT_TRUE(src->isLive());
  EXPECT_FALSE(src->finished());
  EXPECT_NE(src->description().find("corridor"), std::string::npos);
  ASSERT_TRUE(src->camera());
  const auto f = src->next(err);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->image.cols, src->camera()->width);
  EXPECT_EQ(f->image.rows, src->camera()->height);
}

TEST(SimFrameSource, badSpecsAreRefusedWithAMessage) {
  std::string err;
  EXPECT_FALSE(sim::openSimulatorSpec("corridor", err));
  EXPECT_NE(err.find("sim:NAME"), std::string::npos) << err;
  err.clear();
  EXPECT_FALSE(sim::openSimulatorSpec("sim:no-such-scenario", err));
  EXPECT_FALSE(err.empty());
}

TEST(SimFrameSource, sharedSimulationIsNotSteppedUnlessAsked) {
  std::string err;
  auto sc = sim::loadScenario("corridor", err);
  ASSERT_TRUE(sc) << err;
  auto simulation = std::make_shared<sim::Simulation>(*sc);
  auto src = sim::openSimulatorSource(simulation, 200.0, false);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(src->next(err));
  EXPECT_DOUBLE_EQ(simulation->time_s(), 0.0);
}

TEST(PipelineFrameSource, simSpecIsRefusedWithAMessageNamingTheSimulator) {
  // The pipeline module knows no simulator: "sim:" is resolved above it.
  std::string err;
  EXPECT_FALSE(openFrameSource("sim:corridor", err));
  EXPECT_NE(err.find("simulator"), std::string::npos) << err;
  EXPECT_NE(err.find("sim:corridor"), std::string::npos) << err;
}
