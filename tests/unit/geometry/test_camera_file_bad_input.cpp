// Regression tests for the camera file loader against the bad-input corpus
// (issue 12): non-finite numbers, integers out of range (converting them was
// undefined behaviour), matrix sizes whose product overflowed, unknown mount keys.
#include <gtest/gtest.h>

#include "sightline/geometry/camera_model.hpp"

using namespace sightline;

namespace {
std::string good() {
  CameraModel c = CameraModel::withFov(320, 240, 60, Mount{0.3, 20, 0, 0, 0.1, 0});
  c.name = "cam";
  return cameraToYaml(c);
}
std::string replaced(const std::string& from, const std::string& to) {
  std::string s = good();
  const auto i = s.find(from);
  EXPECT_NE(i, std::string::npos) << from;
  if (i != std::string::npos) s.replace(i, from.size(), to);
  return s;
}
void expectRefused(const std::string& text, const std::string& field) {
  const auto r = parseCameraYaml(text);
  EXPECT_FALSE(r.camera) << "accepted; expected an error naming " << field;
  EXPECT_NE(r.error.find(field), std::string::npos) << r.error;
}
}  // namespace

TEST(CameraFileBadInput, goodFile_isAccepted) { EXPECT_TRUE(parseCameraYaml(good()).camera); }

TEST(CameraFileBadInput, nanOrInf_anywhere_isRefusedNamingTheField) {
  expectRefused(replaced("height_m: 0.3", "height_m: .inf"), "mount.height_m");
  expectRefused(replaced("pitch_deg: 20", "pitch_deg: .nan"), "mount.pitch_deg");
  expectRefused(replaced("x_m: 0.1", "x_m: -.inf"), "mount.x_m");
}

TEST(CameraFileBadInput, hugeOrFractionalImageSize_isRefusedBeforeConversion) {
  expectRefused(replaced("image_width: 320", "image_width: 1e300"), "image_width");
  expectRefused(replaced("image_height: 240", "image_height: -1e20"), "image_height");
  expectRefused(replaced("image_width: 320", "image_width: 320.5"), "image_width");
}

TEST(CameraFileBadInput, matrixSizeWhoseProductOverflows_isRefused) {
  expectRefused(replaced("rows: 1\n  cols: 5", "rows: 100000\n  cols: 100000"), "distortion_coefficients.rows");
}

TEST(CameraFileBadInput, unknownMountKey_isRefusedNamingIt) {
  expectRefused(replaced("  y_m: 0", "  y_m: 0\n  tilt_deg: 4"), "mount.tilt_deg");
}
