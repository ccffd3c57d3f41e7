#pragma once
// Pane 2: segmentation — the fused obstacle mask over the camera image, the
// fused intensity, or one detector's evidence, chosen with a selector.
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
  // "mask", "intensity" or a detector name ("colour", "edge", ...).
  QStringList viewIds() const;
  QString currentView() const;
  bool setView(const QString& id);  // false if there is no such view

 signals:
  void viewChanged(const QString& id);

 protected:
  void resizeEvent(QResizeEvent*) override;
  void paintDecorations(QPainter& p) override;

 private:
  void rebuild();
  void syncSelector(const QStringList& detectors);
  QComboBox* selector_;
  FrameResultPtr result_;
  QStringList detectors_;
};

}  // namespace sightline::gui
