#pragma once
// Li et al.'s monocular-image-based distance measurement, MIBDM (seed 001,
// sec. III-IV): four laser spots (or the corners of a floor tile) define two
// parallel floor lines; the pixel width N_QP between the lines on a scan line
// gives the distance of that scan line (eqs 3-7), widths and lateral offsets
// (eqs 6, 10, 11), arena coordinates from a ceiling camera (eqs 8-11), map
// coordinates from odometry (eqs 12-15) and the paper's error metrics (23-24).
//
// Spot order everywhere: 0 = left line near (Ls1), 1 = left line far (Ls2),
// 2 = right line near (Ls3), 3 = right line far (Ls4). "Left" is the robot's
// +y side, which the camera shows at smaller columns.
#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sightline/common/types.hpp"
#include "sightline/geometry/camera_model.hpp"

namespace sightline {

// Four parallel laser pointers fixed to the robot: a left and a right pair
// `spacing_m` apart (2 D_s), each pair with a lower and an upper pointer. All
// four beams share one direction (pitched down, yawed), so on a flat floor the
// spots lie on two parallel lines 2 D_s apart and on a wall facing the rig
// they form a rectangle of the rig's size.
struct LaserRig {
  bool enabled = false;
  double spacing_m = 0.20;                     // 2 D_s: left pair to right pair
  double x_m = 0.15, y_m = 0.0;                // rig centre in the robot frame
  double zLow_m = 0.23, zHigh_m = 0.44;        // heights of the lower / upper pair
  double pitch_deg = 15.0, yaw_deg = 0.0;      // beam direction: down from horizontal, left of +x
  double spotRadius_m = 0.008;                 // 1/e^2 radius of a spot
  cv::Vec3f colour{0.0f, 0.05f, 1.0f};         // BGR in [0,1]: red
  double gain = 1.6;                           // peak added light (1 = full scale)
  bool operator==(const LaserRig&) const = default;

  // Beam origin (robot frame) of spot i and the common unit direction.
  Eigen::Vector3d origin(int i) const;
  Eigen::Vector3d direction() const;
  // Where beam i meets a flat floor z = 0 (robot frame); nullopt if the beams
  // do not point down.
  std::optional<Eigen::Vector3d> floorSpot(int i) const;
  // "" or what is wrong (spacing, heights, a beam that never meets the floor).
  std::string validate() const;
};

// ---- The spot finder ---------------------------------------------------------
struct SpotFinderOptions {
  cv::Vec3f colour{0.0f, 0.0f, 1.0f};  // target hue (BGR, channels > 0.5 are "on")
  int minExcess = 60;      // on-channels minus off-channels, grey levels
  int minArea_px = 2, maxArea_px = 4000;
  double ambiguity = 0.5;  // a second blob with this fraction of the best's weight: ambiguous
};
struct SpotResult {
  std::optional<Eigen::Vector2d> centre;  // weighted centroid, pixels
  double weight = 0;                      // summed excess over the threshold
  int area_px = 0, blobs = 0;
  std::string error;                      // why there is no centre ("" when found)
};
// The single bright spot of the target colour inside `roi` (clipped to the image).
SpotResult findSpot(const cv::Mat3b& image, const cv::Rect& roi, const SpotFinderOptions& opt = {});

struct FourSpots {
  std::array<Eigen::Vector2d, 4> px;  // in the order above
};
struct FourSpotSearch {
  std::optional<FourSpots> spots;
  std::array<SpotResult, 4> each;
  std::string error;  // names the spots not found and why
};
FourSpotSearch findFourSpots(const cv::Mat3b& image, const std::array<cv::Rect, 4>& rois,
                             const SpotFinderOptions& opt = {});
// ROIs (half size `half_px`) around where the rig's spots fall on a flat floor
// for this camera (the paper: "the configuration of the projectors is known").
// A spot that does not project into the image gets an empty ROI.
std::array<cv::Rect, 4> rigRois(const CameraModel& cam, const LaserRig& rig, int half_px = 40);

// ---- MIBDM: range from the pair of parallel lines -----------------------------
struct MibdmSetup {
  double halfSpacing_m = 0.10;  // D_s
  int nMax = 640;               // N_max: image width, pixels
  double thetaH_rad = 0.5;      // theta_H: half the horizontal view angle
  double hs_m = 0;              // h_s of eq 7 (the reference point's offset: D = depth - h_s)
  double cx = 319.5, fy = 500, cy = 239.5;  // for the orientation of the lines' vanishing point
  int imageHeight = 480;
  double visualDomain = 0.6;    // the paper's visual domain: the lower 3/5 of the image
  // From an (undistorted) camera: N_max, theta_H from fx, fy, cy.
  static MibdmSetup fromCamera(const CameraModel& cam, double halfSpacing_m, double hs_m = 0);
};

class Mibdm {
 public:
  // Lines through the spots (undistorted pixels); nullopt and `error` when they
  // do not define two lines that converge away from the robot.
  static std::optional<Mibdm> fromSpots(const FourSpots& s, const MibdmSetup& setup, std::string& error);

  double leftX(double y) const;   // eq 3: column of line Ls1Ls2 on scan line y
  double rightX(double y) const;  // eq 4
  double nqp(double y) const { return rightX(y) - leftX(y); }  // eq 5
  // Eq 7 as printed: N_max / N_QP * D_s * cot(theta_H) - h_s (a depth along the optical axis).
  double distanceEq7(double y) const;
  // Eq 7 on a pitched camera: the same depth turned into a floor distance with
  // the pitch of the lines' vanishing point, minus h_s.
  double distance(double y) const;
  double width(double u1, double u2, double y) const;  // eq 6: D_SR
  double fromLeftLine(double u, double y) const;        // eq 11: D_CP (positive to the right)
  // Orientation of the lines from their vanishing point: camera pitch (down
  // positive) and the lines' heading relative to the optical axis (left positive).
  double pitch_rad() const { return pitch_; }
  double yaw_rad() const { return yaw_; }
  double vanishingRow() const { return vpRow_; }
  // The paper's visual domain (lower 3/5 of the image) and below the vanishing row.
  bool inVisualDomain(double y) const;
  const MibdmSetup& setup() const { return s_; }
  const FourSpots& spots() const { return spots_; }

 private:
  MibdmSetup s_;
  FourSpots spots_;
  double pitch_ = 0, yaw_ = 0, vpRow_ = 0;
};

// Robot-mounted rig: the floor point (robot frame) at an undistorted pixel,
// lines `rigY_m` + D_s (left) and `rigY_m` - D_s (right). `literal` uses eq 7
// as printed. nullopt outside the visual domain.
std::optional<Eigen::Vector2d> mibdmFloorPoint(const Mibdm& m, double u, double y, double rigY_m, bool literal = false);

// Ceiling camera (eqs 8-11): arena X along the camera's view, Y from the left
// wall to the right. (hx) = the camera's X; leftLineY = D_PW_l of the tile's
// left line (eq 10 gives it from a wall edge seen in the image).
struct CeilingFrame {
  double hx_m = 0;
  double leftLineY_m = 0;
};
double wallToLeftLine(const Mibdm& m, double nPWl_px, double y);  // eq 10
Eigen::Vector2d ceilingArenaPoint(const Mibdm& m, const CeilingFrame& f, double u, double y);  // eq 8

// Eqs 12-15: an obstacle h_o ahead and d_x to the side of the robot at map
// (Xr, Yr) with heading theta (from the map's Y axis, clockwise positive, as
// the paper's fig. 8). Eq 13 is printed with "+ d_x sin"; a rotation needs "-".
Eigen::Vector2d mapFromOdometry(double ho_m, double dx_m, double theta_rad, double xr_m, double yr_m);
// Eqs 12-15 in Sightline's frames: a robot-frame floor point (x forward, y
// left) seen from the odometry pose `robot` (x, y, heading CCW from the map's
// x axis) -> map (odometry) coordinates. h_o = x, d_x = -y (to the right),
// and Li's heading, from the map's Y axis clockwise, is pi/2 - theta.
Eigen::Vector2d mapPointFromOdometry(const Pose2D& robot, double x_m, double y_m);

// The paper's error metrics: eq 23 |‖m‖ - ‖r‖| and eq 24 ‖m - r‖ / ‖r‖
// (a fraction; r = truth). Eq 24 is NaN for a truth at the origin.
double liRangeError(const Eigen::Vector2d& measured, const Eigen::Vector2d& truth);
double liRelativeError(const Eigen::Vector2d& measured, const Eigen::Vector2d& truth);

// Undistorted pixel coordinates (the camera's K, no distortion) of a pixel.
Eigen::Vector2d undistortToPixel(const CameraModel& cam, const Eigen::Vector2d& px);

}  // namespace sightline
