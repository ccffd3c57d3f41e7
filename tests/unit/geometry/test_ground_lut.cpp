// Clarke's direct lookup table (seed 003 ch. 4) against the analytic model,
// its file, and ground.model=lut through makeGroundModel.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "sightline/geometry/ground_model.hpp"

namespace sightline {
namespace {

CameraModel lutCamera() {
  CameraModel c = CameraModel::withFov(640, 480, 75.0, Mount{0.22, 18, 1.0, -2.0, 0.05, 0.01});
  c.dist = {-0.28, 0.09, 0.001, -0.0007, -0.01};
  return c;
}

struct RangeError {
  double maxRel = 0;
  long compared = 0, lutOnly = 0;
};

RangeError compare(const GroundModel& lut, const GroundModel& an, double maxRange_m) {
  RangeError e;
  for (int v = 0; v < an.height(); ++v)
    for (int u = 0; u < an.width(); ++u) {
      if (lut.seesFloor(u, v) && !an.seesFloor(u, v)) ++e.lutOnly;
      if (!lut.seesFloor(u, v) || !an.seesFloor(u, v) || an.rangeAtPixel(u, v) > maxRange_m) continue;
      const double a = an.rangeAtPixel(u, v), l = lut.rangeAtPixel(u, v);
      e.maxRel = std::max(e.maxRel, std::abs(l - a) / a);
      ++e.compared;
    }
  return e;
}

TEST(GroundLut, fromADistortedCamera_rangeWithinTwoPercentOfTheAnalyticModel) {
  const CameraModel cam = lutCamera();
  const double maxRange_m = 4.0;
  LutGroundModel lut(cam, std::make_shared<GroundLut>(groundLutFromCamera(cam, 8, maxRange_m)));
  AnalyticGroundModel an(cam);
  const RangeError e = compare(lut, an, maxRange_m);
  EXPECT_EQ(e.lutOnly, 0) << "the table claims floor where the camera sees none";
  EXPECT_LT(e.maxRel, 0.02);
  // The table covers the calibrated area: all but the cells along its edge.
  long analyticInRange = 0;
  for (int v = 0; v < an.height(); ++v)
    for (int u = 0; u < an.width(); ++u) analyticInRange += an.seesFloor(u, v) && an.rangeAtPixel(u, v) <= maxRange_m;
  EXPECT_GT(e.compared, 0.95 * analyticInRange);
  std::printf("[ figures  ] lut step 8 px, range <= %.0f m: max range error %.3f %% over %ld pixels\n", maxRange_m,
              100 * e.maxRel, e.compared);
}

TEST(GroundLut, pinholeCamera_isReproducedExactlyByTheRationalInterpolation) {
  const CameraModel cam = CameraModel::withFov(320, 240, 60.0, Mount{0.3, 25, -2.0, 3.0, 0.0, 0.0});
  LutGroundModel lut(cam, std::make_shared<GroundLut>(groundLutFromCamera(cam, 16)));
  AnalyticGroundModel an(cam);
  EXPECT_LT(compare(lut, an, 1e9).maxRel, 1e-6);
}

TEST(GroundLut, floorToPixel_invertsPixelToFloor) {
  const CameraModel cam = lutCamera();
  LutGroundModel lut(cam, std::make_shared<GroundLut>(groundLutFromCamera(cam, 8, 4.0)));
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{{320, 400}, {50.5, 470}, {600, 300}, {333, 260}}) {
    const auto f = lut.pixelToFloor(u, v);
    ASSERT_TRUE(f) << u << "," << v;
    const auto px = lut.floorToPixel(f->x_m, f->y_m);
    ASSERT_TRUE(px) << u << "," << v;
    EXPECT_NEAR(px->x(), u, 0.01);
    EXPECT_NEAR(px->y(), v, 0.01);
  }
  EXPECT_FALSE(lut.floorToPixel(-2.0, 0.0)) << "behind the robot is not in the table";
}

TEST(GroundLut, file_roundTripsAndBadFilesAreNamed) {
  const CameraModel cam = lutCamera();
  const GroundLut t = groundLutFromCamera(cam, 16, 3.0);
  std::string err;
  const auto back = parseGroundLut(groundLutToJson(t), err);
  ASSERT_TRUE(back) << err;
  EXPECT_EQ(back->nodeCols, t.nodeCols);
  for (size_t i = 0; i < t.x_m.size(); ++i) {
    ASSERT_EQ(std::isnan(back->x_m[i]), std::isnan(t.x_m[i])) << i;
    if (!std::isnan(t.x_m[i])) {
      EXPECT_DOUBLE_EQ(back->x_m[i], t.x_m[i]);
    }
  }
  EXPECT_FALSE(parseGroundLut("{\"format\": \"camera\"}", err));
  EXPECT_NE(err.find("format"), std::string::npos) << err;
  EXPECT_FALSE(parseGroundLut("not json", err));
  EXPECT_NE(err.find("JSON"), std::string::npos) << err;
  std::string text = groundLutToJson(t);
  text.replace(text.find("\"step_px\":16"), 12, "\"step_px\":15");
  EXPECT_FALSE(parseGroundLut(text, err));
  EXPECT_NE(err.find("node_cols"), std::string::npos) << err;
  EXPECT_FALSE(readGroundLut("/nonexistent/lut.json", err));
  EXPECT_NE(err.find("cannot open"), std::string::npos) << err;
}

TEST(GroundLut, unknownOrBadOptionalFields_areRefusedByName) {
  const GroundLut t = groundLutFromCamera(lutCamera(), 64, 3.0);
  const nlohmann::json good = nlohmann::json::parse(groundLutToJson(t));
  std::string err;
  ASSERT_TRUE(parseGroundLut(good.dump(), err)) << err;
  auto refused = [&](const char* key, const nlohmann::json& value) {
    nlohmann::json j = good;
    j[key] = value;
    return !parseGroundLut(j.dump(), err);
  };
  EXPECT_TRUE(refused("max_rang_m", 3.0));  // a misspelling is not ignored
  EXPECT_NE(err.find("unknown field 'max_rang_m'"), std::string::npos) << err;
  EXPECT_TRUE(refused("max_range_m", -1.0));
  EXPECT_NE(err.find("max_range_m"), std::string::npos) << err;
  EXPECT_TRUE(refused("max_range_m", "far"));
  EXPECT_NE(err.find("max_range_m"), std::string::npos) << err;
  EXPECT_TRUE(refused("source", 7));
  EXPECT_NE(err.find("'source'"), std::string::npos) << err;
  EXPECT_FALSE(refused("max_range_m", 0.0)) << err;  // 0 = no limit
}

TEST(GroundLut, makeGroundModel_lutNeedsATableOfTheCamerasSize) {
  const CameraModel cam = lutCamera();
  setGroundLut(nullptr);
  try {
    makeGroundModel(cam, std::string("lut"));
    ADD_FAILURE() << "no table: must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--ground-lut"), std::string::npos) << e.what();
  }
  CameraModel small = cam;
  small.width = 320;
  small.height = 240;
  setGroundLut(std::make_shared<GroundLut>(groundLutFromCamera(small, 8)));
  EXPECT_THROW(makeGroundModel(cam, std::string("lut")), std::invalid_argument);
  setGroundLut(std::make_shared<GroundLut>(groundLutFromCamera(cam, 8, 4.0)));
  const auto g = makeGroundModel(cam, std::string("lut"));
  EXPECT_EQ(g->kind(), "lut");
  setGroundLut(nullptr);
}

}  // namespace
}  // namespace sightline
