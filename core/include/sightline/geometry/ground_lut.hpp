#pragma once
// Clarke's direct lookup table (seed 003, ch. 4): each pixel's floor point
// stored rather than computed from a camera model. Clarke fills the table from
// a floor chessboard's corners and interpolates between them; here the table
// holds a grid of nodes every `step_px` pixels, and a pixel between four nodes
// takes their rational-bilinear interpolation: the nodes carry a weight w and
// the floor point is sum(b_k w_k p_k) / sum(b_k w_k) with the bilinear factors
// b_k. With w proportional to the ray's downward slope, a pinhole camera's
// pixel -> floor map (a plane homography) is reproduced exactly; with w = 1 it
// is plain bilinear interpolation. A node that does not see the floor (above
// the horizon, or beyond the table's range) is invalid, and so is every pixel
// whose cell touches it: the validity mask. File format: docs/calibration.md.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sightline/geometry/camera_model.hpp"

namespace sightline {

struct GroundLut {
  int imageWidth = 0, imageHeight = 0;
  int step_px = 8;
  int nodeCols = 0, nodeRows = 0;  // node (i, j) sits at pixel (i * step_px, j * step_px)
  // Per node, row-major; x_m NaN where the node does not see the floor.
  std::vector<double> x_m, y_m, w;
  double maxRange_m = 0;  // nodes farther than this were left invalid (0: no limit)
  std::string source;     // what the table was made from (free text)

  bool nodeValid(int i, int j) const;
  // Interpolated floor point at pixel (u, v); nullopt outside the valid area.
  std::optional<Eigen::Vector2d> lookup(double u, double v) const;
  // Node count for an image size and step.
  static int nodesFor(int pixels, int step_px) { return (pixels - 1 + step_px - 1) / step_px + 1; }
};

// The table of a calibrated camera (intrinsics, distortion, mount): each
// node's ray meets the floor plane; nodes beyond `maxRange_m` (0: no limit)
// are left invalid.
GroundLut groundLutFromCamera(const CameraModel& camera, int step_px = 8, double maxRange_m = 0);

// JSON file (docs/calibration.md); errors name the file and the field.
std::string groundLutToJson(const GroundLut& lut);
std::optional<GroundLut> parseGroundLut(const std::string& text, std::string& error);
std::optional<GroundLut> readGroundLut(const std::string& path, std::string& error);
std::string writeGroundLut(const std::string& path, const GroundLut& lut);  // atomic; error or ""

}  // namespace sightline
