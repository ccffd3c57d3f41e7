// Regression tests for the learned floor model loader against the bad-input
// corpus (issue 12): NaN / Inf in the model, absurd matrix sizes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>

#include "sightline/perception/detectors.hpp"

using namespace sightline;

namespace {
std::string model(const std::string& mean, const std::string& var, const std::string& extra = "per_pixel: 0\n") {
  return "%YAML:1.0\n---\nformat: sightline-floor-model\nspace: rgb\n"
         "mean: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: f\n   data: [ " + mean + " ]\n"
         "variance: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: f\n   data: [ " + var + " ]\n" + extra;
}
// A file of this test's own: ctest runs the cases of this suite side by side.
std::string tempModelPath(const char* tag) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return (std::filesystem::temp_directory_path() /
          ("sightline_floor_" + std::string(tag) + "_" + info->name() + "_" + std::to_string(::getpid()) + ".yml"))
      .string();
}
std::string load(const std::string& text, ColourFloorModel& m) {
  const auto path = tempModelPath("bad");
  std::ofstream(path) << text;
  const std::string err = m.load(path);
  std::filesystem::remove(path);
  return err;
}
}  // namespace

TEST(FloorModelBadInput, goodModel_loads) {
  ColourFloorModel m;
  EXPECT_EQ(load(model("0.4, 0.35, 0.3", "0.01, 0.01, 0.02"), m), "");
  EXPECT_TRUE(m.valid);
}

TEST(FloorModelBadInput, nanOrInf_isRefused_andTheOldModelKept) {
  ColourFloorModel m;
  m.mean = {0.1f, 0.2f, 0.3f};
  for (const auto& [mean, var] : {std::pair{".nan, 0.35, 0.3", "0.01, 0.01, 0.02"},
                                  std::pair{"0.4, 0.35, 0.3", "0.01, .inf, 0.02"}}) {
    const std::string err = load(model(mean, var), m);
    EXPECT_NE(err.find("NaN or Inf"), std::string::npos) << err;
    EXPECT_FALSE(m.valid);
    EXPECT_FLOAT_EQ(m.mean[0], 0.1f);
  }
}

TEST(FloorModelBadInput, perPixelMapOfAbsurdSize_isAnErrorNotACrash) {
  ColourFloorModel m;
  const std::string err = load(model("0.4, 0.35, 0.3", "0.01, 0.01, 0.02",
                                     "per_pixel: 1\nmean_map: !!opencv-matrix\n   rows: 200000\n   cols: 200000\n"
                                     "   dt: \"3f\"\n   data: [ 0.1, 0.5, 0.0 ]\n"),
                               m);
  EXPECT_NE(err.find("'mean_map' claims more elements than the file holds"), std::string::npos) << err;
  EXPECT_FALSE(m.valid);
}

TEST(FloorModelBadInput, nulBytes_areRefusedBeforeOpenCvLoopsOnThem) {
  // Found by fuzz_floor_model: OpenCV 4.6's YAML reader never returns on this.
  std::string text = "%YAML:1.0\n---space: sssss" + std::string(63, '\xff') + "sss";
  text += std::string(1, '\0') + "%YAML:12.0\n--&&&&&&&&ssssss" + std::string(1, '\0') + "%YAML:12.0\n--&&&&&\n&&-\n-&fot:";
  ColourFloorModel m;
  const auto path = tempModelPath("nul");
  std::ofstream(path, std::ios::binary) << text;
  const std::string err = m.load(path);
  std::filesystem::remove(path);
  EXPECT_NE(err.find("NUL byte at offset 91"), std::string::npos) << err;
  EXPECT_FALSE(m.valid);
}

TEST(FloorModelBadInput, anIndentedFirstKey_isRefusedBeforeOpenCvLoopsOnIt) {
  // Found by fuzz_floor_model in CI (a third OpenCV 4.6 YAML reader hang):
  // indented top-level matrix fields, then a dedented line.
  ColourFloorModel m;
  const std::string err = load("%YAML:1.0\n   rows: 3\n   cols: 1\n   dt: f\nncv-matri 0gb\n", m);
  EXPECT_NE(err.find("line 2: the first key is indented"), std::string::npos) << err;
  EXPECT_FALSE(m.valid);
  EXPECT_EQ(load(model("0.4, 0.35, 0.3", "0.01, 0.01, 0.02"), m), "");  // indented matrix fields under a key are fine
}

TEST(FloorModelBadInput, linesOfFourDashes_areRefusedBeforeOpenCvLoopsOnThem) {
  // Found by fuzz_floor_model (a second OpenCV 4.6 YAML reader hang).
  ColourFloorModel m;
  const std::string err = load("%YAML:1.0\n----for\n----formasightline-floor-model\n", m);
  EXPECT_NE(err.find("line 2: only the document marker"), std::string::npos) << err;
  EXPECT_FALSE(m.valid);
  EXPECT_EQ(load(model("0.4, 0.35, 0.3", "0.01, 0.01, 0.02"), m), "");  // "---" itself is fine
}

TEST(FloorModelBadInput, contentAfterTheDocumentEnd_isRefusedBeforeOpenCvLoopsOnIt) {
  // Found by fuzz_floor_model on Dec 24 (a fourth OpenCV 4.6 YAML reader hang):
  // a "-" after the document end marker "...".
  ColourFloorModel m;
  std::string err = load("%YAML:1.0\n---\nm: 1\n...\n-\n", m);
  EXPECT_NE(err.find("line 5: nothing may follow the document end marker"), std::string::npos) << err;
  err = load("%YAML:1.0\n---\nm: 1\n...-\ns: 0\n", m);
  EXPECT_NE(err.find("line 4: nothing may follow the document end marker"), std::string::npos) << err;
  EXPECT_FALSE(m.valid);
  // A model that ends with "..." (and comments or blank lines after it) is fine.
  EXPECT_EQ(load(model("0.4, 0.35, 0.3", "0.01, 0.01, 0.02") + "...\n# end\n\n", m), "");
  EXPECT_TRUE(m.valid);
}

TEST(FloorModelBadInput, loadText_readsTheTextOfAModelFile_asLoadReadsTheFile) {
  const std::string good = model("0.4, 0.35, 0.3", "0.01, 0.01, 0.02");
  ColourFloorModel fromFile, fromText;
  ASSERT_EQ(load(good, fromFile), "");
  ASSERT_EQ(fromText.loadText(good, "floor.yml"), "");
  EXPECT_TRUE(fromText.valid);
  EXPECT_EQ(fromText.mean, fromFile.mean);
  EXPECT_EQ(fromText.variance, fromFile.variance);
  // A refusal names what the caller called the text, and keeps the old model.
  fromText.mean = {0.1f, 0.2f, 0.3f};
  fromText.valid = false;
  const std::string err = fromText.loadText(model(".nan, 0.35, 0.3", "0.01, 0.01, 0.02"), "floor.yml");
  EXPECT_NE(err.find("floor model 'floor.yml'"), std::string::npos) << err;
  EXPECT_NE(err.find("NaN or Inf"), std::string::npos) << err;
  EXPECT_FALSE(fromText.valid);
  EXPECT_FLOAT_EQ(fromText.mean[0], 0.1f);
  // JSON is told from YAML by its first byte, as OpenCV does for a file.
  cv::FileStorage fs(".json", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "format" << "sightline-floor-model" << "space" << "rgb";
  fs << "mean" << cv::Mat(fromFile.mean).reshape(1, 1) << "variance" << cv::Mat(fromFile.variance).reshape(1, 1);
  const std::string json = fs.releaseAndGetString();
  ASSERT_EQ(json.substr(0, 1), "{");
  ColourFloorModel fromJson;
  ASSERT_EQ(fromJson.loadText(json, "floor.json"), "");
  EXPECT_EQ(fromJson.mean, fromFile.mean);
}

TEST(FloorModelBadInput, aFolderInsteadOfAFile_isAnErrorNotACrash) {
  // The read of a directory threw out of load() (an error string is its contract).
  const auto dir = tempModelPath("dir");
  std::filesystem::create_directories(dir);
  ColourFloorModel m;
  const std::string err = m.load(dir);
  std::filesystem::remove_all(dir);
  EXPECT_NE(err.find("cannot read floor model '" + dir + "'"), std::string::npos) << err;
  EXPECT_FALSE(m.valid);
}
