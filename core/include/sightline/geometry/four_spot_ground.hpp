#pragma once
// `ground.model = four_spot`: Li's MIBDM (seed 001 eqs 3-7, 11) as a per-pixel
// ground model. The floor point of a pixel comes from the two parallel lines
// the four laser spots define — not from the camera's mount: the camera gives
// only N_max, theta_H (from fx), the distortion to undo, and fy, cy for the
// pitch of the lines' vanishing point. Only pixels in the paper's visual
// domain (the lower 3/5 of the image) see the floor; above it the method
// "only provides directions".
#include <memory>

#include "sightline/geometry/four_spot.hpp"
#include "sightline/geometry/ground_model.hpp"

namespace sightline {

// Four spots found once on a flat floor (the paper builds its lines "before the
// robot begins to move"), in image pixels as seen (distorted).
struct FourSpotCalibration {
  FourSpots spots;
  double halfSpacing_m = 0.10;  // D_s
  double rigY_m = 0;            // lateral position of the lines' centre in the robot frame
  int width = 0, height = 0;    // image size the spots were found in
};

// The spots a perfectly built rig would give on a flat floor for this camera:
// the floor rectangle +-0.10 m across, at the distances seen on rows 0.55 H
// and 0.9 H of the centre column, projected through the camera. The default of
// `ground.model = four_spot` when no calibration is set.
FourSpotCalibration idealFourSpotCalibration(const CameraModel& cam);

class FourSpotGroundModel final : public GroundModel {
 public:
  // Throws std::invalid_argument when the spots do not define the lines or are
  // for another image size (the message says which).
  FourSpotGroundModel(const CameraModel& cam, const FourSpotCalibration& cal);
  std::string kind() const override { return "four_spot"; }
  std::optional<FloorPoint> pixelToFloor(double u, double v) const override;
  std::optional<Eigen::Vector2d> floorToPixel(double x_m, double y_m) const override;
  const Mibdm& mibdm() const { return *m_; }

 private:
  std::optional<FloorPoint> fromUndistorted(double u, double v) const;
  std::optional<Mibdm> m_;
  FourSpotCalibration cal_;
};

// The calibration `ground.model = four_spot` uses (nullptr: the ideal one for the camera).
void setFourSpotCalibration(std::shared_ptr<const FourSpotCalibration> cal);
std::shared_ptr<const FourSpotCalibration> fourSpotCalibration();

}  // namespace sightline
