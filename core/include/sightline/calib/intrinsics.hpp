#pragma once
// Intrinsic calibration from views of a chessboard or a ChArUco board (Zhang's method through
// cv::calibrateCamera, plumb_bob distortion). Views are screened as they are
// added: no board, a blurred board, a view too like one already kept, or an
// image of another size are refused with the reason.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/calib/board.hpp"
#include "sightline/geometry/camera_model.hpp"

namespace sightline::calib {

struct IntrinsicsOptions {
  double maxEdgeWidth_px = 5.0;  // boards with wider (blurrier) edges are refused (sharp: 1.5-3.5)
  // A view whose corners lie on average closer than this fraction of the image
  // diagonal to those of a kept view is a near-duplicate (adds no information).
  double minCornerShift = 0.005;
  int minViews = 5;                 // fewer kept views: no calibration
};

enum class ViewVerdict { Kept, NoBoard, Blurred, Duplicate, WrongSize, Unreadable };
const char* toString(ViewVerdict v);

struct ViewRecord {
  std::string name;
  ViewVerdict verdict = ViewVerdict::NoBoard;
  double edgeWidth_px = 0;  // when a board was found
  ViewParams params;        // when a board was found
  std::vector<cv::Point2f> corners;  // the corners found (a ChArUco view may show part of the board)
  std::vector<int> ids;              // corners[k] is the board's inner corner ids[k]
  std::vector<cv::Point2f> grid;     // every inner corner, extended from the found ones (fullGridCorners)
  cv::Size imageSize;                // of the image screened (empty when unreadable)
};

// How much of each figure's useful range the kept views span, 0..1 (ROS's
// ranges: x and y 0.7, size 0.4, skew 0.5), plus the extremes.
struct Coverage {
  double x = 0, y = 0, size = 0, skew = 0;
  ViewParams min, max;
};

struct IntrinsicsResult {
  CameraModel camera;  // mount left at its defaults
  double rms_px = 0;
  std::vector<std::string> viewNames;
  std::vector<double> viewRms_px;
};

class IntrinsicsCalibrator {
 public:
  IntrinsicsCalibrator(BoardSpec board, IntrinsicsOptions opt = {});
  // Screens and, when it passes, keeps the view. The record says why not.
  const ViewRecord& addView(const std::string& name, const cv::Mat& image);
  // addView in two steps, for a live source whose refused frames are only
  // counted: screen against the views recorded so far, then (perhaps) record.
  ViewRecord screenView(const std::string& name, const cv::Mat& image) const;
  const ViewRecord& record(ViewRecord view);
  void addUnreadable(const std::string& name);
  const std::vector<ViewRecord>& views() const { return views_; }
  int keptCount() const;
  Coverage coverage() const;
  cv::Size imageSize() const { return size_; }
  // Calibrates from the kept views; false and a message naming the problem
  // (too few views) otherwise.
  bool calibrate(const std::string& cameraName, IntrinsicsResult& out, std::string& error) const;

 private:
  BoardSpec board_;
  IntrinsicsOptions opt_;
  cv::Size size_;
  std::vector<ViewRecord> views_;
};

}  // namespace sightline::calib
