// render -> process -> eval with defaults on the main built-in scenarios. The
// figures are printed; the assertions are floors that a broken detector,
// ground model or renderer would not reach (the aims are in the README).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {
std::string runCapture(const std::string& cmd, int& rc) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) {
    rc = -1;
    return out;
  }
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  rc = pclose(p);
  return out;
}
std::string firstLine(const fs::path& p) {
  std::ifstream in(p);
  std::string l;
  std::getline(in, l);
  return l;
}
}  // namespace

class RenderProcessEval : public ::testing::TestWithParam<std::string> {};

TEST_P(RenderProcessEval, defaults_meetAccuracyFloor) {
  const std::string sc = GetParam();
  const fs::path work = fs::temp_directory_path() / ("sightline_e2e_" + sc);
  fs::remove_all(work);
  const std::string cli = SIGHTLINE_CLI;
  int rc = 0;
  std::string out = runCapture(cli + " render --scenario " + sc + " --frames 6 --fps 2 --out " + (work / "gt").string(), rc);
  ASSERT_EQ(rc, 0) << out;
  for (const char* d : {"images", "gt_masks", "depth"}) EXPECT_TRUE(fs::exists(work / "gt" / d / "000005.png")) << d;
  EXPECT_EQ(firstLine(work / "gt" / "poses.csv"), "frame,t_s,x_m,y_m,theta_rad");
  out = runCapture(cli + " process --camera " + (work / "gt" / "camera.yaml").string() + " --input " +
                       (work / "gt" / "images").string() + " --out " + (work / "pred").string(),
                   rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_EQ(firstLine(work / "pred" / "contacts.csv"), "frame,image,column,row,x_m,y_m,range_m,bearing_rad");
  {
    std::ifstream in(work / "pred" / "summary.json");
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j["frames_processed"], 6);
    EXPECT_TRUE(j["median_ms"].contains("total"));
  }
  out = runCapture(cli + " eval --json --pred " + (work / "pred").string() + " --gt " + (work / "gt").string(), rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  std::printf("[%s] %s\n", sc.c_str(), j.dump().c_str());
  EXPECT_EQ(j["frames"], 6);
  ASSERT_FALSE(j["floor_iou"].is_null());
  EXPECT_GT(j["floor_iou"].get<double>(), 0.80);
  if (j["contacts"].get<long long>() > 20) {
    EXPECT_LT(j["range_rel_median"].get<double>(), 0.15);
  }
  fs::remove_all(work);
}

INSTANTIATE_TEST_SUITE_P(BuiltinScenarios, RenderProcessEval, ::testing::Values("corridor", "office", "arena"));
