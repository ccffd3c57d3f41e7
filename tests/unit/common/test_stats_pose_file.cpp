#include <gtest/gtest.h>

#include <cmath>

#include "sightline/common/planar.hpp"
#include "sightline/common/pose_file.hpp"
#include "sightline/common/stats.hpp"

using namespace sightline;

TEST(Stats, quantileByNearestRank_medianIsUpperMiddle_emptyIsNaN) {
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_DOUBLE_EQ(median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(median({4, 1, 3, 2}), 3.0);  // index round(0.5 * 3) = 2 of 1 2 3 4
  const std::vector<double> v{10, 0, 9, 1, 8, 2, 7, 3, 6, 4, 5};
  EXPECT_DOUBLE_EQ(quantile(v, 0.9), 9.0);
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(quantile(v, 2.0), 10.0);  // clamped
}

TEST(Planar, pointSegmentDistance_interiorEndpointAndDegenerate) {
  EXPECT_DOUBLE_EQ(pointSegmentDistance(1, 2, 0, 0, 3, 0), 2.0);
  EXPECT_DOUBLE_EQ(pointSegmentDistance(-3, 4, 0, 0, 3, 0), 5.0);  // beyond a: distance to a
  EXPECT_DOUBLE_EQ(pointSegmentDistance(1, 1, 1, 1, 1, 1), 0.0);
  EXPECT_DOUBLE_EQ(pointSegmentDistance(4, 1, 1, 1, 1, 1), 3.0);
}

TEST(PoseFile, renderLayoutIsRead) {
  std::vector<TimedPose> p;
  const std::string err = parsePoseFile(
      "frame,t_s,x_m,y_m,theta_rad\n0,0.0000,1.00000,2.00000,0.500000\n1,0.1000,1.1,2.0,-0.25\n", "poses.csv", p);
  ASSERT_TRUE(err.empty()) << err;
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[1].frame, 1);
  EXPECT_DOUBLE_EQ(p[1].t_s, 0.1);
  EXPECT_DOUBLE_EQ(p[0].pose.y_m, 2.0);
  EXPECT_DOUBLE_EQ(p[1].pose.theta_rad, -0.25);
}

TEST(PoseFile, badFilesAreRefusedNamingTheLine) {
  std::vector<TimedPose> p;
  EXPECT_NE(parsePoseFile("x,y\n0,0,0,0,0\n", "f", p).find("line 1"), std::string::npos);
  EXPECT_NE(parsePoseFile("frame,t_s,x_m,y_m,theta_rad\n0,0,0,0,0\n1,0,abc,0,0\n", "f", p).find("line 3"),
            std::string::npos);
  EXPECT_NE(parsePoseFile("frame,t_s,x_m,y_m,theta_rad\n0,0,0,0\n", "f", p).find("line 2"), std::string::npos);
  EXPECT_NE(parsePoseFile("frame,t_s,x_m,y_m,theta_rad\n0,0,0,0,0,7\n", "f", p).find("line 2"), std::string::npos);
  EXPECT_NE(parsePoseFile("frame,t_s,x_m,y_m,theta_rad\n0,0,0,0,0\n2,0,0,0,0\n", "f", p).find("line 3"),
            std::string::npos);
  EXPECT_NE(parsePoseFile("frame,t_s,x_m,y_m,theta_rad\n0,0,nan,0,0\n", "f", p).find("line 2"), std::string::npos);
  EXPECT_FALSE(parsePoseFile("frame,t_s,x_m,y_m,theta_rad\n", "f", p).empty());
  EXPECT_NE(readPoseFile("/nonexistent/poses.csv", p).find("cannot open"), std::string::npos);
}
