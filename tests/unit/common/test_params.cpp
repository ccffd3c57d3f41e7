#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "sightline/common/latest_slot.hpp"
#include "sightline/common/params.hpp"

using namespace sightline;

namespace {
ParamTable table() {
  ParamTable t({
      {"colour.threshold", "Colour threshold", "", ParamType::Double, 0.5, 0, 10, 0.1, "help", "Colour"},
      {"edge.blur_passes", "Blur passes", "", ParamType::Int, 8, 0, 20, 1, "help", "Edge"},
      {"edge.enabled", "Edge enabled", "", ParamType::Bool, 1, 0, 1, 1, "help", "Edge"},
      {"colour.space", "Colour space", "", ParamType::Choice, 0, 0, 1, 1, "help", "Colour", {"rgb", "hs"}},
  });
  t.addRename("colour.thresh", "colour.threshold");
  return t;
}
}  // namespace

TEST(Params, defaults_andTypedAccess) {
  const ParamTable t = table();
  ParamValues v(&t);
  EXPECT_DOUBLE_EQ(v.get("colour.threshold"), 0.5);
  EXPECT_EQ(v.getInt("edge.blur_passes"), 8);
  EXPECT_TRUE(v.getBool("edge.enabled"));
  EXPECT_EQ(v.getChoice("colour.space"), "rgb");
  EXPECT_THROW(v.get("nope"), std::out_of_range);
}

TEST(Params, badValues_rejectedWithKey_previousValueStays) {
  const ParamTable t = table();
  ParamValues v(&t);
  EXPECT_NE(v.set("colour.threshold", 11).find("colour.threshold"), std::string::npos);
  EXPECT_NE(v.set("colour.threshold", std::nan("")).find("colour.threshold"), std::string::npos);
  EXPECT_NE(v.set("edge.blur_passes", 2.5).find("edge.blur_passes"), std::string::npos);
  EXPECT_NE(v.setFromString("edge.enabled", "maybe").find("edge.enabled"), std::string::npos);
  EXPECT_NE(v.setFromString("colour.space", "lab").find("colour.space"), std::string::npos);
  EXPECT_NE(v.applyAssignment("bogus=1").find("bogus"), std::string::npos);
  EXPECT_FALSE(v.applyAssignment("noequals").empty());
  EXPECT_FALSE(v.setFromString("colour.threshold", "1.5x").empty());
  EXPECT_DOUBLE_EQ(v.get("colour.threshold"), 0.5);
  EXPECT_EQ(v.getInt("edge.blur_passes"), 8);
  EXPECT_EQ(v.applyAssignment("colour.space=hs"), "");
  EXPECT_EQ(v.getChoice("colour.space"), "hs");
  EXPECT_EQ(v.applyAssignment("colour.thresh=2"), "");  // renamed key still accepted
  EXPECT_DOUBLE_EQ(v.get("colour.threshold"), 2);
}

TEST(Params, preset_saveLoad_roundTrip_andAllOrNothing) {
  const ParamTable t = table();
  ParamValues v(&t);
  ASSERT_EQ(v.set("colour.threshold", 3.25), "");
  ASSERT_EQ(v.set("edge.enabled", 0), "");
  const auto path = (std::filesystem::temp_directory_path() / "sightline_preset_test.json").string();
  ASSERT_EQ(v.savePreset(path), "");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp~"));
  ParamValues w(&t);
  ASSERT_EQ(w.loadPreset(path), "");
  EXPECT_EQ(v, w);
  // A preset with one bad value changes nothing.
  nlohmann::json j = v.toJson();
  j["values"]["colour.threshold"] = 1.0;
  j["values"]["edge.blur_passes"] = 99;
  ParamValues x(&t);
  const std::string err = x.fromJson(j);
  EXPECT_NE(err.find("edge.blur_passes"), std::string::npos);
  EXPECT_DOUBLE_EQ(x.get("colour.threshold"), 0.5);
  {
    std::ofstream(path) << "{ not json";
  }
  EXPECT_NE(x.loadPreset(path).find("not valid JSON"), std::string::npos);
  std::remove(path.c_str());
}

TEST(LatestSlot, newerValueReplacesOlder_andCountsDrop) {
  LatestSlot<int> slot;
  slot.put(1);
  slot.put(2);
  slot.put(3);
  EXPECT_EQ(slot.dropped(), 2u);
  EXPECT_EQ(slot.tryTake(), 3);
  EXPECT_FALSE(slot.tryTake().has_value());
}

namespace {
const DoubleParam kTestThreshold{"colour.threshold"};
const IntParam kTestBlur{"edge.blur_passes"};
const BoolParam kTestEdge{"edge.enabled"};
const ChoiceParam kTestSpace{"colour.space"};
}  // namespace

TEST(ParamKeys, typedAccess_readsTheNamedValue) {
  const ParamTable t = table();
  ParamValues v(&t);
  ASSERT_TRUE(v.set("colour.threshold", 2.5).empty());
  ASSERT_TRUE(v.setFromString("colour.space", "hs").empty());
  EXPECT_DOUBLE_EQ(v.get(kTestThreshold), 2.5);
  EXPECT_EQ(v.get(kTestBlur), 8);
  EXPECT_TRUE(v.get(kTestEdge));
  EXPECT_EQ(v.get(kTestSpace), "hs");
  EXPECT_EQ(v.index(kTestSpace), 1);
}

TEST(ParamKeys, check_reportsMissingAndMistypedKeys) {
  const ParamTable good = table();
  // This test's own keys all resolve against its table...
  std::vector<std::string> errs;
  for (const auto& e : checkDeclaredParamKeys(good))
    if (e.find("colour.threshold") != std::string::npos || e.find("edge.") != std::string::npos ||
        e.find("colour.space") != std::string::npos)
      errs.push_back(e);
  EXPECT_TRUE(errs.empty()) << errs.front();
  // ...and a table without them, or with another type, is reported key by key.
  const ParamTable other({{"colour.threshold", "t", "", ParamType::Int, 1, 0, 10, 1, "", "g"}});
  const auto bad = checkDeclaredParamKeys(other);
  auto mentions = [&](const std::string& s) {
    for (const auto& e : bad)
      if (e.find(s) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(mentions("'colour.threshold' is read as double but declared int"));
  EXPECT_TRUE(mentions("'edge.blur_passes' is not in the table"));
}
