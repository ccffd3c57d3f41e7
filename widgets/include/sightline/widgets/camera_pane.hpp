#pragma once
// Pane 1: the live camera image with overlays — floor contacts as dots coloured
// by range, range labels, the horizon of the floor, and Li et al.'s obstacle
// boxes and Hough wall lines (seed 001) when the "li" detector runs.
#include <memory>
#include <vector>

#include <QRectF>

#include "sightline/geometry/camera_model.hpp"
#include "sightline/pipeline/frame_result.hpp"
#include "sightline/widgets/image_pane.hpp"

namespace sightline::gui {

class CameraPane : public ImagePane {
  Q_OBJECT
 public:
  explicit CameraPane(QWidget* parent = nullptr);
  // The camera the frames come from (for the horizon); may be called again when it changes.
  void setCamera(const CameraModel& camera);
  // Ranges at or beyond this are drawn green, near ones red.
  void setRangeScale(double far_m) { far_m_ = far_m; }
  double rangeScale() const { return far_m_; }
  void showResult(const FrameResultPtr& r);
  const std::vector<int>& horizonRows() const { return horizon_; }
  // Draws a red frame and banner while the e-stop is engaged.
  void setEstop(bool on);
  bool estopShown() const { return estop_; }

 protected:
  void paintOverlay(QPainter& p) override;
  void paintDecorations(QPainter& p) override;

 private:
  // Draws boxes and lines; returns the label rectangles it drew (image pixels).
  std::vector<QRectF> paintLiOverlay(QPainter& p, const SegmentationResult& seg);
  void paintEstopAndInfo(QPainter& p);
  FrameResultPtr result_;
  std::vector<int> horizon_;
  double far_m_ = 3.0;
  bool estop_ = false;
};

}  // namespace sightline::gui
