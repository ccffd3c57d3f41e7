// random:SEED — deterministic, valid (closed room, free start, room to drive).
#include <gtest/gtest.h>

#include "free_space.hpp"
#include "sightline/sim/world.hpp"

using namespace sightline;
using namespace sightline::sim;

TEST(RandomScenario, sameSeed_sameScenario_otherSeed_otherScenario) {
  EXPECT_EQ(scenarioToJson(randomScenario(42)), scenarioToJson(randomScenario(42)));
  EXPECT_NE(scenarioToJson(randomScenario(42)), scenarioToJson(randomScenario(43)));
  std::string err;
  const auto s = loadScenario("random:42", err);
  ASSERT_TRUE(s) << err;
  EXPECT_EQ(s->name, "random:42");
  EXPECT_EQ(scenarioToJson(*s), scenarioToJson(randomScenario(42)));
  for (const char* bad : {"random:", "random:abc", "random:-3", "random:1.5"}) {
    EXPECT_FALSE(loadScenario(bad, err).has_value()) << bad;
    EXPECT_NE(err.find("random:<seed>"), std::string::npos) << err;
  }
}

TEST(RandomScenario, fiftySeeds_closedRoom_freeStart_roomToDrive_saneLightAndFloor) {
  int textures[5] = {};
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const Scenario s = randomScenario(seed);
    SCOPED_TRACE("seed " + std::to_string(seed));
    Eigen::Vector2d lo, hi;
    test::wallBounds(s, lo, hi);
    const Eigen::Vector2d size = hi - lo;
    EXPECT_GE(size.x(), 4.0);
    EXPECT_LE(size.x(), 8.0);
    EXPECT_GE(size.y(), 4.0);
    EXPECT_LE(size.y(), 8.0);
    // Start inside, clear by 0.5 m, with a free lane of 1 m ahead.
    EXPECT_GT(s.start.x_m, lo.x());
    EXPECT_LT(s.start.x_m, hi.x());
    EXPECT_FALSE(discCollides(s.world, s.start.x_m, s.start.y_m, 0.5));
    for (double d = 0; d <= 1.0; d += 0.1)
      EXPECT_FALSE(discCollides(s.world, s.start.x_m + d * std::cos(s.start.theta_rad),
                                s.start.y_m + d * std::sin(s.start.theta_rad), s.robot.radius_m + 0.15));
    // Cluttered, and almost all of the floor reachable (gaps wider than the robot).
    const size_t n = s.world.boxes.size() + s.world.cylinders.size() + s.world.balls.size() + s.world.walls.size() - 4;
    EXPECT_GE(n, 5u);
    const double area = test::reachableArea(s, lo, hi, 0.05);
    EXPECT_GT(area, 0.6 * size.x() * size.y());
    // Sane light and sensor noise; the floor one of the existing textures.
    EXPECT_LT(s.world.light.direction.z(), 0);
    EXPECT_GE(s.world.light.brightness, 0.5);
    EXPECT_LE(s.world.light.brightness, 1.2);
    EXPECT_GE(s.world.light.ambient + s.world.light.diffuse, 0.7);
    EXPECT_LE(s.world.noiseSigma, 3.0);
    ++textures[static_cast<int>(s.world.floor.texture)];
    // And the whole thing survives the JSON loader (start and obstacles valid).
    std::string err;
    const auto back = parseScenarioJson(scenarioToJson(s), err);
    ASSERT_TRUE(back) << err;
    EXPECT_NEAR(back->start.theta_rad, s.start.theta_rad, 1e-12);  // written in degrees
    EXPECT_EQ(back->world.boxes.size(), s.world.boxes.size());
    const auto again = parseScenarioJson(scenarioToJson(*back), err);
    ASSERT_TRUE(again) << err;
    EXPECT_EQ(scenarioToJson(*again), scenarioToJson(*back));
  }
  for (int t = 0; t < 5; ++t) EXPECT_GT(textures[t], 0) << floorTextureName(static_cast<FloorTexture>(t));
}
