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
// What the robot drove over is a pattern of strokes as wide as it measured
// them, with floor on both sides: the shaded side of a 1 cm cable has the
// grout's grey, but it stands higher in the image than the grout is wide and
// lies under the cable's lit top, and is not taken for grout (apply()).
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/types.hpp"
#include "sightline/geometry/ground_model.hpp"

namespace sightline::detail {

struct BlendTest;  // colour_driven.cpp

class DrivenOverColours {
 public:
  struct Colour {
    cv::Vec3f mean, var;
    double seenAt_m = 0;  // odometer reading when the safe region last held it
    double width_m = 0;   // median stroke width of its pixels in the safe region on the floor (0: not measured)
  };
  static constexpr int kMaxColours = 2;
  static constexpr double kForget_m = 20.0;   // dropped after this much travel without it in the safe region
  static constexpr double kMinShare = 0.02;   // of the safe region: less is noise (specks, blur)
  static constexpr double kMaxShare = 0.5;    // more is the region's main colour, or an obstacle filling it
  static constexpr double kMissing_m = 0.3;   // a candidate absent this long (travel) starts over
  static constexpr double kLineWidth_m = 0.04;  // widest stroke of a confirmed colour taken as floor pattern
  // A confirmed colour's strokes (a line's width across it, on the floor) as
  // measured in the safe region: strokes of that colour up to this many times
  // as wide, plus one pixel for the mixed pixels at their edges, are its
  // pattern (at most kLineWidth_m). A 1 cm cable's shaded side is as high in
  // the image as a floor stroke (distance / camera height) times as wide: 2.5
  // cm at 0.5 m, twice 1 cm grout, so it is not taken for the grout.
  static constexpr double kWidthFactor = 1.5;

  void reset();
  // After the frame's evidence from the main model (`evidence` >= 0.5 is
  // obstacle): follows the colour of the safe-region pixels called obstacle,
  // with the forward travel since the previous frame's odometry pose; promotes
  // it after `driveM` metres. `maxD` is eq. 5.1's threshold for "the same colour".
  void update(const cv::Mat& bgr, const cv::Mat1b& region, const cv::Rect& box, const cv::Mat1f& evidence,
              const std::optional<Pose2D>& pose, double driveM, float maxD, const GroundModel* ground = nullptr);
  // Lowers the evidence of the pixels within eq. 5.1 of a confirmed colour
  // (the same ramp as the main model: evidence = clamp((D - lo) * inv)) or,
  // when `floorMean` (the main model's colour) is given, of a blend of the two
  // (the mixed pixels along a grout line's edges). Only thin strokes are
  // lowered: a pixel's stroke is 1 / sqrt(1 / r^2 + 1 / c^2) of its runs of
  // such pixels along the row (r) and down the column (c), in metres on the
  // floor, and it must be at most kWidthFactor times the widest confirmed
  // colour's measured width plus the row's pixel (kLineWidth_m when none was
  // measured, and at most that). A column run at most kLineWidth_m long right
  // below an obstacle pixel that no floor colour explains is kept: it is the
  // shaded side of a low object (a cable's lit top over its grout-grey side),
  // and a stroke of pattern has floor on both sides. Needs the ground model of
  // the image's size.
  void apply(const cv::Mat& bgr, const GroundModel* ground, float lo, float inv, cv::Mat1f& evidence,
             const cv::Vec3f* floorMean = nullptr);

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
  cv::Mat1f rowLen_;  // apply(): 1 / (a candidate's row run on the floor)^2 in 1/m^2; update(): column runs, m
  std::vector<float> strokes_;    // update(): stroke widths of the safe region's pattern pixels
  cv::Size scaleFor_;
  std::vector<float> across_;     // metres per pixel along each row
  std::vector<double> downSum_;   // metres down the rows above each row
  std::vector<float> rowBuf_;     // apply(): a second colour's row
  std::vector<std::uint64_t> bits_;  // apply(): candidate bits of this row and the one above
  std::vector<int> colStart_;     // apply(): the open run's first row per column
  std::vector<std::uint8_t> capped_;  // apply(): the open run's column has an obstacle pixel just above it
  std::vector<double> limit_;     // apply(): 1 / (the widest pattern stroke per row)^2, 1/m^2
  void prepareScale(const GroundModel& g);
  double measureWidth(const cv::Rect& box);
  void prepareLimits(int H);
  using BlendTests = std::vector<BlendTest>;
  void loweredRow(const uchar* q, int W, const float (*lut)[3][256], const BlendTests& blends, float lo, float inv,
                  const float* e, float* l);
  void closeColumnRun(int u, int start, int end, cv::Mat1f& evidence);
};

}  // namespace sightline::detail
