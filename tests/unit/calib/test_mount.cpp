// Mount calibration on renders of a floor chessboard seen by cameras with
// known mounts (issue 9: height within 5 mm, pitch/roll within 0.3 deg, yaw
// within 0.5 deg, x/y within 1 cm).
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "board_render.hpp"
#include "sightline/calib/mount.hpp"

namespace sightline::calib {
namespace {
using test::BoardRenderer;
constexpr double kDeg = M_PI / 180;

struct MountCase {
  const char* name;
  Mount mount;
  BoardPlacement place;
  bool distorted;
  bool flipped;  // the board lies turned by 180 degrees (the detector's order starts at the other end)
  double square_m = 0.05;
  double hfov_deg = 70;
};

std::ostream& operator<<(std::ostream& os, const MountCase& c) { return os << c.name; }

// The board's pose on the floor, built independently of boardCornersOnFloor:
// its corner-row direction (the long side) along the robot's y axis turned by
// the placement's yaw; origin at corner (0, 0).
void floorPose(const BoardSpec& b, const BoardPlacement& p, bool flipped, Eigen::Matrix3d& R, Eigen::Vector3d& t) {
  const double yaw = p.yaw_deg * kDeg + (flipped ? M_PI : 0.0);
  const Eigen::Vector3d along(-std::sin(yaw), std::cos(yaw), 0);  // +y turned by yaw
  const Eigen::Vector3d across(std::cos(yaw), std::sin(yaw), 0);  // +x turned by yaw
  R.col(0) = along;
  R.col(1) = across;
  R.col(2) = along.cross(across);
  const Eigen::Vector3d half = R * Eigen::Vector3d((b.cols - 1) * b.square_m / 2, (b.rows - 1) * b.square_m / 2, 0);
  t = Eigen::Vector3d(p.centre_x_m, p.centre_y_m, 0) - half;
}

class MountCalibration : public ::testing::TestWithParam<MountCase> {};

TEST_P(MountCalibration, recoversTheMount) {
  const MountCase& mc = GetParam();
  CameraModel cam = CameraModel::withFov(640, 480, mc.hfov_deg, mc.mount);
  if (mc.distorted) cam.dist = {-0.18, 0.04, 0.0005, -0.0004, 0.0};
  const BoardSpec board{8, 5, mc.square_m};
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  floorPose(board, mc.place, mc.flipped, R, t);
  cv::Mat img = BoardRenderer(cam).renderOnFloor(board, R, t);
  // A camera's softness and sensor noise: blur sigma 0.7 px, noise sigma 4 grey levels (fixed seed).
  cv::GaussianBlur(img, img, {0, 0}, 0.7);
  cv::Mat noise(img.size(), CV_16SC3);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 0, 4);
  img.convertTo(img, CV_16SC3);
  img += noise;
  img.convertTo(img, CV_8UC3);
  if (const char* d = std::getenv("SIGHTLINE_CALIB_DUMP")) cv::imwrite(std::string(d) + "/" + mc.name + ".png", img);
  const auto corners = findBoard(img, board, BoardDetector::SectorBased);
  ASSERT_TRUE(corners) << "board not found in the render";
  CameraModel intrinsicsOnly = cam;
  intrinsicsOnly.mount = Mount{};
  MountResult r;
  std::string err;
  ASSERT_TRUE(calibrateMount(intrinsicsOnly, board, mc.place, {*corners}, r, err)) << err;
  const Mount& m = r.mount;
  EXPECT_NEAR(m.height_m, mc.mount.height_m, 0.005);
  EXPECT_NEAR(m.pitch_deg, mc.mount.pitch_deg, 0.3);
  EXPECT_NEAR(m.roll_deg, mc.mount.roll_deg, 0.3);
  EXPECT_NEAR(m.yaw_deg, mc.mount.yaw_deg, 0.5);
  EXPECT_NEAR(m.x_m, mc.mount.x_m, 0.01);
  EXPECT_NEAR(m.y_m, mc.mount.y_m, 0.01);
  EXPECT_LT(r.rms_px, 1.0);  // the shallowest view's far squares are a few pixels tall
  std::printf("[ figures  ] %s: dh %+.1f mm, dpitch %+.3f, droll %+.3f, dyaw %+.3f deg, dx %+.1f, dy %+.1f mm, "
              "rms %.3f px\n",
              mc.name, 1000 * (m.height_m - mc.mount.height_m), m.pitch_deg - mc.mount.pitch_deg,
              m.roll_deg - mc.mount.roll_deg, m.yaw_deg - mc.mount.yaw_deg, 1000 * (m.x_m - mc.mount.x_m),
              1000 * (m.y_m - mc.mount.y_m), r.rms_px);
}

// Mount {height, pitch, roll, yaw, x, y}; placement {x, y, yaw}.
INSTANTIATE_TEST_SUITE_P(
    KnownMounts, MountCalibration,
    ::testing::Values(MountCase{"low_shallow", {0.15, 10, 1.5, -2, 0.05, 0.02}, {0.55, 0.0, 0}, false, false, 0.04, 80},
                      MountCase{"h25_p20", {0.25, 20, -2, 3, -0.03, 0.04}, {0.55, 0.05, 0}, false, true},
                      MountCase{"h35_p30_distorted", {0.35, 30, 3, -3, 0.08, -0.03}, {0.6, -0.05, 0}, true, false},
                      MountCase{"high_steep", {0.5, 40, -1, 1, 0.02, -0.05}, {0.6, 0.0, 0}, false, false},
                      MountCase{"board_yawed", {0.3, 25, 0.5, -1, 0.0, 0.0}, {0.55, 0.08, 30}, true, true}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(MountCalibrationInput, noViewsOrSquareBoard_areRefusedWithAReason) {
  const CameraModel cam = CameraModel::withFov(640, 480, 70.0);
  MountResult r;
  std::string err;
  EXPECT_FALSE(calibrateMount(cam, {8, 5, 0.05}, {}, {}, r, err));
  EXPECT_NE(err.find("no view"), std::string::npos) << err;
  EXPECT_FALSE(calibrateMount(cam, {6, 6, 0.05}, {}, {std::vector<cv::Point2f>(36)}, r, err));
  EXPECT_NE(err.find("square pattern"), std::string::npos) << err;
}

TEST(MountFromPose, invertsTheCameraModelsRotation) {
  CameraModel c;
  c.mount = {0.2, 17, -2.5, 4, 0.03, -0.01};
  Eigen::Matrix3d R = c.robotFromCamera();
  cv::Matx33d Rc;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Rc(i, j) = R(i, j);
  const Mount m = mountFromPose(Rc, {0.03, -0.01, 0.2});
  EXPECT_NEAR(m.pitch_deg, 17, 1e-9);
  EXPECT_NEAR(m.roll_deg, -2.5, 1e-9);
  EXPECT_NEAR(m.yaw_deg, 4, 1e-9);
  EXPECT_NEAR(m.height_m, 0.2, 1e-12);
}

}  // namespace
}  // namespace sightline::calib
