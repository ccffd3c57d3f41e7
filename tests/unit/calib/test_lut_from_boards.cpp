// Clarke's direct mapping from floor-board views (seed 003 sec. 4.2): the table
// built without a camera model agrees with the true camera's analytic model.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "board_render.hpp"
#include "sightline/calib/lut_from_boards.hpp"
#include "sightline/geometry/ground_model.hpp"

namespace sightline::calib {
namespace {

// The board's pose for a placement with yaw 0 (long side along robot y),
// optionally turned by 180 degrees.
void pose(const BoardSpec& b, const BoardPlacement& p, bool flipped, Eigen::Matrix3d& R, Eigen::Vector3d& t) {
  const double s = flipped ? -1 : 1;
  R.col(0) = Eigen::Vector3d(0, s, 0);
  R.col(1) = Eigen::Vector3d(s, 0, 0);
  R.col(2) = Eigen::Vector3d(0, 0, -1);
  t = Eigen::Vector3d(p.centre_x_m, p.centre_y_m, 0) -
      R * Eigen::Vector3d((b.cols - 1) * b.square_m / 2, (b.rows - 1) * b.square_m / 2, 0);
}

TEST(LutFromBoards, threePlacements_rangeWithinTwoPercentOfTheTrueCamera) {
  CameraModel cam = CameraModel::withFov(640, 480, 70.0, Mount{0.25, 25, 1.0, -1.5, 0.03, 0.0});
  cam.dist = {-0.12, 0.02, 0, 0, 0};
  const BoardSpec board{8, 5, 0.05};
  const test::BoardRenderer r(cam);
  std::vector<FloorBoardView> views;
  const std::vector<std::pair<BoardPlacement, bool>> places = {
      {{0.65, 0.0, 0}, false}, {{0.95, 0.0, 0}, true}, {{0.8, 0.05, 0}, false}};
  for (const auto& [p, flipped] : places) {
    Eigen::Matrix3d R;
    Eigen::Vector3d t;
    pose(board, p, flipped, R, t);
    const auto corners = findBoard(r.renderOnFloor(board, R, t), board, BoardDetector::SectorBased);
    ASSERT_TRUE(corners) << p.centre_x_m << "," << p.centre_y_m;
    views.push_back({*corners, p});
  }
  const GroundLut t = groundLutFromBoards(views, board, {cam.width, cam.height}, 8);
  LutGroundModel lut(cam, std::make_shared<GroundLut>(t));
  AnalyticGroundModel truth(cam);
  double maxRel = 0;
  long compared = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      if (!lut.seesFloor(u, v)) continue;
      ASSERT_TRUE(truth.seesFloor(u, v));
      const double a = truth.rangeAtPixel(u, v), l = lut.rangeAtPixel(u, v);
      maxRel = std::max(maxRel, std::abs(l - a) / a);
      ++compared;
    }
  EXPECT_GT(compared, 12000) << "the boards cover too little of the image";  // 17792 when written
  EXPECT_LT(maxRel, 0.02);
  std::printf("[ figures  ] lut from 3 floor boards: max range error %.2f %% over %ld pixels\n", 100 * maxRel,
              compared);
}

}  // namespace
}  // namespace sightline::calib
