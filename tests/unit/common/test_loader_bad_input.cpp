// Regression tests for the pose file and preset loaders against the bad-input
// corpus (issue 12).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sightline/common/params.hpp"
#include "sightline/common/pose_file.hpp"

using namespace sightline;

TEST(PoseFileBadInput, frameNumberBeyondTheIntegerRange_isRefusedNamingTheLine) {
  // 1e300 used to be converted to long long: undefined behaviour.
  std::vector<TimedPose> p;
  const std::string hdr = "frame,t_s,x_m,y_m,theta_rad\n";
  for (const char* frame : {"1e300", "-1e300", "9.3e18", "1e16"}) {
    const std::string err = parsePoseFile(hdr + "0,0,0,0,0\n" + frame + ",0,0,0,0\n", "p.csv", p);
    EXPECT_NE(err.find("p.csv line 3"), std::string::npos) << frame << ": " << err;
  }
  EXPECT_EQ(parsePoseFile(hdr + "999999999999999,0,0,0,0\n", "p.csv", p), "");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].frame, 999999999999999LL);
}

TEST(PresetBadInput, errorFromAFile_namesTheFileAndTheKey) {
  ParamTable t({ParamSpec{"a.x", "x", "", ParamType::Double, 0.5, 0, 1, 0.1, "", "", {}}});
  ParamValues v(&t);
  const auto path = (std::filesystem::temp_directory_path() / "sightline_bad_preset.json").string();
  std::ofstream(path) << R"({"format":"sightline-preset","values":{"a.x":7}})";
  const std::string err = v.loadPreset(path);
  EXPECT_NE(err.find("preset '" + path + "'"), std::string::npos) << err;
  EXPECT_NE(err.find("'a.x'"), std::string::npos) << err;
  EXPECT_DOUBLE_EQ(v.get("a.x"), 0.5);  // the old value stays
  std::filesystem::remove(path);
}
