#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "sightline/geometry/camera_model.hpp"

using namespace sightline;

namespace {
CameraModel sample() {
  CameraModel c = CameraModel::withFov(424, 240, 65, Mount{0.08, 12.5, -1, 2, 0.03, -0.01});
  c.name = "irat";
  c.dist = {-0.2, 0.05, 0.001, 0.002, 0.0};
  return c;
}
std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  if (i != std::string::npos) s.replace(i, from.size(), to);
  return s;
}
}  // namespace

TEST(CameraFile, writeThenRead_roundTrips) {
  const CameraModel c = sample();
  const auto path = (std::filesystem::temp_directory_path() / "sightline_cam_rt.yaml").string();
  ASSERT_EQ(writeCameraFile(path, c), "");
  const auto r = readCameraFile(path);
  ASSERT_TRUE(r.camera) << r.error;
  EXPECT_EQ(r.camera->width, 424);
  EXPECT_EQ(r.camera->name, "irat");
  EXPECT_NEAR(r.camera->fx, c.fx, 1e-6);
  EXPECT_NEAR(r.camera->dist[3], 0.002, 1e-12);
  EXPECT_NEAR(r.camera->mount.pitch_deg, 12.5, 1e-12);
  EXPECT_NEAR(r.camera->mount.y_m, -0.01, 1e-12);
  std::remove(path.c_str());
}

TEST(CameraFile, missingField_isNamed) {
  const std::string y = cameraToYaml(sample());
  auto r = parseCameraYaml(replace(y, "image_height", "image_heigth"));
  EXPECT_FALSE(r.camera);
  EXPECT_NE(r.error.find("image_height"), std::string::npos) << r.error;
  r = parseCameraYaml(replace(y, "pitch_deg", "pitch"));
  EXPECT_FALSE(r.camera);
  EXPECT_NE(r.error.find("mount.pitch_deg"), std::string::npos) << r.error;
  r = parseCameraYaml(replace(y, "mount:", "mounting:"));
  EXPECT_NE(r.error.find("mount"), std::string::npos) << r.error;
}

TEST(CameraFile, malformedField_isNamed) {
  const std::string y = cameraToYaml(sample());
  auto r = parseCameraYaml(replace(y, "rows: 3\n  cols: 3", "rows: 2\n  cols: 3"));
  EXPECT_FALSE(r.camera);
  EXPECT_NE(r.error.find("camera_matrix"), std::string::npos) << r.error;
  r = parseCameraYaml(replace(y, "height_m: 0.08", "height_m: [oops"));
  EXPECT_FALSE(r.camera);
  r = parseCameraYaml(replace(y, "height_m: 0.08", "height_m: abc"));
  EXPECT_NE(r.error.find("mount.height_m"), std::string::npos) << r.error;
  r = parseCameraYaml("just a string");
  EXPECT_FALSE(r.camera);
  r = parseCameraYaml(replace(y, "plumb_bob", "fisheye"));
  EXPECT_NE(r.error.find("distortion_model"), std::string::npos) << r.error;
}

TEST(CameraFile, unreadableFile_givesMessage) {
  const auto r = readCameraFile("/nonexistent/dir/camera.yaml");
  EXPECT_FALSE(r.camera);
  EXPECT_NE(r.error.find("cannot open"), std::string::npos);
}
