// Measured four-spot positions on file (four_spot_file.hpp): the round trip,
// and each malformed file refused with a one-line message naming the field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sightline/geometry/four_spot_file.hpp"

using namespace sightline;

namespace {
CameraModel spotCamera() { return CameraModel::withFov(640, 480, 60, Mount{0.5, 17, 0, 0, 0.1, 0}); }

std::string withSpots(const std::string& spots, const std::string& extra = "") {
  return R"({"format": "sightline-four-spot", "version": 1, "image_width": 640, "image_height": 480,
             "spacing_m": 0.2)" +
         extra + R"(, "spots_px": )" + spots + "}";
}
}  // namespace

TEST(FourSpotFile, roundTrip_keepsSpotsSpacingAndSize_andBuildsTheGroundModel) {
  const CameraModel cam = spotCamera();
  FourSpotCalibration cal = idealFourSpotCalibration(cam);
  cal.rigY_m = 0.03;
  std::string err;
  const auto back = parseFourSpotCalibration(fourSpotCalibrationToJson(cal), err);
  ASSERT_TRUE(back) << err;
  EXPECT_EQ(back->width, 640);
  EXPECT_EQ(back->height, 480);
  EXPECT_DOUBLE_EQ(back->halfSpacing_m, cal.halfSpacing_m);
  EXPECT_DOUBLE_EQ(back->rigY_m, 0.03);
  for (int i = 0; i < 4; ++i) EXPECT_LT((back->spots.px[i] - cal.spots.px[i]).norm(), 1e-9) << i;
  const FourSpotGroundModel g(cam, *back);
  const auto p = g.pixelToFloor(320, 400);
  ASSERT_TRUE(p);
  EXPECT_GT(p->x_m, 0.3);

  const auto path = std::filesystem::temp_directory_path() / "sightline_four_spot_test.json";
  ASSERT_EQ(writeFourSpotCalibration(path.string(), cal), "");
  ASSERT_TRUE(readFourSpotCalibration(path.string(), err)) << err;
  std::filesystem::remove(path);
  EXPECT_FALSE(readFourSpotCalibration(path.string(), err));
  EXPECT_NE(err.find("cannot open four-spot file"), std::string::npos) << err;
}

TEST(FourSpotFile, malformedFiles_areRefusedNamingTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{", "not valid JSON"},
      {R"({"format": "sightline-ground-lut"})", "not a four-spot file"},
      {withSpots("[[1, 2], [3, 4]]"), "four [u, v] pixels"},
      {withSpots("[[1, 2], [3, 4], [5], [7, 8]]"), "Ls3 (right near) must be [u, v]"},
      {withSpots("[[1, 2], [3, 4], [5, 6], [700, 8]]"), "Ls4 (right far) lies outside the 640x480 image"},
      {withSpots("[[1, 2], [3, 4], [5, 6], [7, 8]]", R"(, "rig_y_m": "left")"), "'rig_y_m' must be a number"},
      {R"({"format": "sightline-four-spot", "version": 2})", "only version 1"},
      {R"({"format": "sightline-four-spot", "version": 1, "image_width": 640, "image_height": 480,
           "spacing_m": 0, "spots_px": []})", "'spacing_m' must be in"},
  };
  for (const auto& [text, expected] : cases) {
    std::string err;
    EXPECT_FALSE(parseFourSpotCalibration(text, err)) << text;
    EXPECT_NE(err.find(expected), std::string::npos) << text << " -> " << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  }
  // Well-formed but no pair of lines: the ground model refuses it (what `process --four-spot` reports).
  std::string err;
  const auto flat = parseFourSpotCalibration(withSpots("[[300, 400], [300, 400], [340, 400], [340, 400]]"), err);
  ASSERT_TRUE(flat) << err;
  EXPECT_THROW(FourSpotGroundModel(spotCamera(), *flat), std::invalid_argument);
}
