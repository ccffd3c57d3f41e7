#pragma once
// Floor colours the robot has driven over. Clarke's colour model (seed 003
// ch. 5) is one colour; a tiled floor has two (tile and grout) and a rug
// more, and the second is called obstacle everywhere. A colour that the safe
// region keeps holding (beside the modelled floor colour, not filling it)
// while the robot drives forward `colour.driven_over_m` is floor: the safe
// region lies in the footprint's path a few decimetres ahead, so the robot
// has driven over it — something standing there would have been hit, or
// stopped the robot first. Such colours are added to the floor model; one not
// seen in the safe region for kForget_m of travel is dropped again.
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/types.hpp"
#include "sightline/geometry/ground_model.hpp"

namespace sightline::detail {

class DrivenOverColours {
 public:
  struct Colour {
    cv::Vec3f mean, var;
    double seenAt_m = 0;  // odometer reading when the safe region last held it
  };
  static constexpr int kMaxColours = 2;
  static constexpr double kForget_m = 20.0;   // dropped after this much travel without it in the safe region
  static constexpr double kMinShare = 0.02;   // of the safe region: less is noise (specks, blur)
  static constexpr double kMaxShare = 0.5;    // more is the region's main colour, or an obstacle filling it
  static constexpr double kMissing_m = 0.3;   // a candidate absent this long (travel) starts over
  static constexpr double kLineWidth_m = 0.04;  // widest run of a confirmed colour taken as floor pattern

  void reset();
  // After the frame's evidence from the main model (`evidence` >= 0.5 is
  // obstacle): follows the colour of the safe-region pixels called obstacle,
  // with the forward travel since the previous frame's odometry pose; promotes
  // it after `driveM` metres. `maxD` is eq. 5.1's threshold for "the same colour".
  void update(const cv::Mat& bgr, const cv::Mat1b& region, const cv::Rect& box, const cv::Mat1f& evidence,
              const std::optional<Pose2D>& pose, double driveM, float maxD);
  // Lowers the evidence of the pixels within eq. 5.1 of a confirmed colour
  // (the same ramp as the main model: evidence = clamp((D - lo) * inv)).
  // Only thin runs (at most kLineWidth_m across the floor, along a row or down a
  // column) are lowered; needs the ground model of the image's size.
  void apply(const cv::Mat& bgr, const GroundModel* ground, float lo, float inv, cv::Mat1f& evidence);

  const std::vector<Colour>& confirmed() const { return confirmed_; }
  double candidateTravel_m() const { return candidate_ ? travel_m_ : 0.0; }
  double odometer_m() const { return odometer_m_; }

 private:
  std::vector<Colour> confirmed_;
  std::optional<Colour> candidate_;
  double travel_m_ = 0, missing_m_ = 0, odometer_m_ = 0;
  std::optional<Pose2D> last_;
  cv::Mat1b outliers_;
  cv::Mat1f lowered_;
  cv::Size scaleFor_;
  std::vector<float> across_;     // metres per pixel along each row
  std::vector<double> downSum_;   // metres down the rows above each row
  std::vector<float> rowBuf_;     // apply(): a second colour's row
  std::vector<std::uint64_t> bits_;  // apply(): candidate bits of this row and the one above
  std::vector<int> colStart_;     // apply(): the open run's first row per column
  void prepareScale(const GroundModel& g);
};

}  // namespace sightline::detail
