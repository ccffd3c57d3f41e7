#pragma once
// The comparison view: every enabled detector's evidence on the current frame
// side by side with the input and the fused mask (renderComparisonFigure), and
// a button that exports that figure as one PNG.
#include "sightline/pipeline/frame_result.hpp"
#include "sightline/widgets/image_pane.hpp"

class QToolButton;

namespace sightline::gui {

class ComparisonPane : public ImagePane {
  Q_OBJECT
 public:
  explicit ComparisonPane(QWidget* parent = nullptr);
  // Keeps the result; redraws the figure only while the pane is visible.
  void showResult(const FrameResultPtr& r);
  const FrameResultPtr& result() const { return result_; }
  // Tiles in the figure now shown (0 before the first frame).
  int tileCount() const { return tiles_; }

 signals:
  void exportRequested();

 protected:
  void resizeEvent(QResizeEvent*) override;
  void showEvent(QShowEvent*) override;

 private:
  void rebuild();
  QToolButton* export_;
  FrameResultPtr result_;
  int tiles_ = 0;
};

}  // namespace sightline::gui
