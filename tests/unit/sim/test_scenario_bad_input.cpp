// Regression tests for the scenario loader against the bad-input corpus and
// the fuzzer (issue 12).
#include <gtest/gtest.h>

#include "sightline/sim/world.hpp"

using namespace sightline;

namespace {
const char* kGood = R"({"name":"t","rooms":[{"min":[-1,-2],"max":[5,2]}],
  "walls":[{"a":[2,1],"b":[2,-1],"height_m":0.12}]})";
std::string withWallHeight(const std::string& h) {
  std::string s = kGood;
  s.replace(s.find("0.12"), 4, h);
  return s;
}
}  // namespace

TEST(ScenarioBadInput, goodScenario_isAccepted) {
  std::string err;
  EXPECT_TRUE(sim::parseScenarioJson(kGood, err)) << err;
}

TEST(ScenarioBadInput, numberOverflowingADouble_isAnErrorNotAnException) {
  // nlohmann throws out_of_range (not parse_error) for 1e999; it escaped the loader.
  std::string err;
  EXPECT_FALSE(sim::parseScenarioJson(withWallHeight("1e999"), err));
  EXPECT_NE(err.find("not valid JSON"), std::string::npos) << err;
}

TEST(ScenarioBadInput, absurdlyLargeNumber_isRefusedNamingTheField) {
  std::string err;
  EXPECT_FALSE(sim::parseScenarioJson(withWallHeight("1e300"), err));
  EXPECT_NE(err.find("walls[0].height_m"), std::string::npos) << err;
  EXPECT_TRUE(sim::parseScenarioJson(withWallHeight("1e4"), err)) << err;
}
