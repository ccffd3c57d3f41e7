#pragma once
// Pane 2: segmentation — the fused obstacle mask over the camera image, the
// fused intensity, or one detector's evidence, chosen with a selector that lists
// every detector; a detector that is not enabled is said to be off, not shown stale.
// Which view is shown is a setting of this pane (it used to be the core
// parameter "fusion.view"); the detectors come from the detector registry.
#include <string>

#include <QStringList>

#include "sightline/pipeline/frame_result.hpp"
#include "sightline/widgets/image_pane.hpp"

class QComboBox;

namespace sightline::gui {

class SegmentationPane : public ImagePane {
  Q_OBJECT
 public:
  static constexpr const char* kMask = "mask";
  static constexpr const char* kIntensity = "intensity";

  explicit SegmentationPane(QWidget* parent = nullptr);
  void showResult(const FrameResultPtr& r);
  // "mask" (the fused mask), "intensity", then every registered detector
  // ("colour", "edge", "temporal", "histogram", "li", ...), enabled or not.
  QStringList viewIds() const;
  // The text of the selector entry for `id` (says "off" for a detector that is not enabled).
  QString viewLabel(const QString& id) const;
  // True when the current view is a detector that did not run on the shown frame
  // (the pane then says so instead of showing an image).
  bool showingDisabledNotice() const { return disabledNotice_; }
  QString currentView() const;
  bool setView(const QString& id);  // false if there is no such view

 signals:
  void viewChanged(const QString& id);

 protected:
  void resizeEvent(QResizeEvent*) override;
  void paintDecorations(QPainter& p) override;

 private:
  void rebuild();
  void syncSelector(const FrameResult& r);
  QComboBox* selector_;
  FrameResultPtr result_;
  QStringList detectors_, enabled_;
  bool disabledNotice_ = false;
};

}  // namespace sightline::gui
