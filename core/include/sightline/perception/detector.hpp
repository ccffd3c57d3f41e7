#pragma once
// A detector turns a frame (and, where it needs one, the previous frame and the
// odometry between them) into obstacle evidence: a float map in [0,1] of the
// frame's size (1 = obstacle), plus optional overlays (boxes, lines) and
// diagnostics. Detectors are declared once in the detector registry
// (detector_registry.hpp).
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/common/params.hpp"
#include "sightline/common/types.hpp"
#include "sightline/geometry/ground_model.hpp"

namespace sightline {

struct ColourFloorModel;

// Li et al. (seed 001 §II, §V): an obstacle's bounding box; the bottom
// mid-point is the obstacle's image coordinate.
struct ObstacleBox {
  cv::Rect box;
  cv::Point bottomMid;
  bool onFloor = false;  // bottomMid sees the floor (filled by the segmenter)
  FloorPoint floor;      // floor point of bottomMid (if onFloor)
};

// A line in the image (e.g. a Hough wall line, Li et al. §II.5) and, where
// both ends see the floor, on the floor in the robot frame.
struct WallLine {
  cv::Point a, b;
  bool onFloor = false;  // filled by the segmenter
  FloorPoint floorA, floorB;
};

struct DetectorInput {
  const Frame* frame = nullptr;          // current frame (BGR)
  const cv::Mat* gray = nullptr;         // current frame as 8-bit grey
  const Frame* previous = nullptr;       // previous frame or nullptr
  const cv::Mat* previousGray = nullptr; // previous grey or nullptr
  const GroundModel* ground = nullptr;   // pixel <-> floor (its camera(): intrinsics, mount)
  const CameraModel* camera = nullptr;   // = &ground->camera()
  const cv::Mat* floorVisible = nullptr; // 8U, 255 where the pixel sees the floor (below horizon)
  // Odometry pose at the capture of this frame and of the previous one, where
  // known (Frame::odomPose); two-frame detectors build the floor homography
  // between the two views from them.
  std::optional<Pose2D> odomPose, previousOdomPose;
  const ParamValues* params = nullptr;
};

// The common result of every detector.
struct Evidence {
  cv::Mat1f map;  // [0,1], frame size
  std::map<std::string, double> diagnostics;
  // Optional overlays drawn by the panes (image coordinates; the segmenter
  // adds their floor points).
  std::vector<ObstacleBox> boxes;
  std::vector<WallLine> lines;
};

class Detector {
 public:
  virtual ~Detector() = default;
  virtual std::string name() const = 0;  // stable id: "colour", "edge", "temporal", ...
  virtual void detect(const DetectorInput& in, Evidence& out) = 0;
  virtual void reset() {}
  // An offline-learned floor colour model (`learn-floor`); only detectors that
  // declare `needs.colourModel` use it.
  virtual void setFloorModel(const ColourFloorModel&) {}
};

}  // namespace sightline
