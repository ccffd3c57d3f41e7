#include "sightline/widgets/comparison_pane.hpp"

#include <algorithm>

#include <QToolButton>

#include "sightline/widgets/comparison_figure.hpp"

namespace sightline::gui {

ComparisonPane::ComparisonPane(QWidget* parent) : ImagePane(tr("Method comparison"), parent) {
  setObjectName("comparison");
  export_ = new QToolButton(this);
  export_->setObjectName("exportComparison");
  export_->setText(tr("Export figure (Ctrl+F12)"));
  export_->setToolTip(tr("Save this comparison (input, each enabled detector, fused mask) as one PNG "
                         "at full resolution into the screenshot folder"));
  export_->setFocusPolicy(Qt::NoFocus);
  export_->setAutoRaise(true);
  export_->setStyleSheet("QToolButton{color:#e6e8ec;padding:0 8px;}");
  connect(export_, &QToolButton::clicked, this, &ComparisonPane::exportRequested);
  setPlaceholder(tr("waiting for frames…"));
}

void ComparisonPane::resizeEvent(QResizeEvent* e) {
  ImagePane::resizeEvent(e);
  const int w = export_->sizeHint().width();
  export_->setGeometry(width() - w - 2, 0, w, kTitleHeight);
}

void ComparisonPane::showEvent(QShowEvent* e) {
  ImagePane::showEvent(e);
  rebuild();
}

void ComparisonPane::showResult(const FrameResultPtr& r) {
  if (!r) return;
  result_ = r;
  if (isVisible()) rebuild();
}

void ComparisonPane::rebuild() {
  if (!result_) return;
  // Same count as comparisonTiles(): input + each non-empty evidence + fused mask.
  tiles_ = result_->frame.image.empty() ? 0 : 2;
  if (tiles_)
    for (const auto& [name, ev] : result_->seg.evidence) tiles_ += ev.map.empty() ? 0 : 1;
  // About the pane's width per row of tiles: sharp on screen without full-resolution cost.
  const int cols = comparisonLayout(tiles_, QSize(4, 3), 4).columns;
  const int tileW = cols > 0 ? std::clamp(width() / cols, 120, 640) : 320;
  setImage(renderComparisonFigure(*result_, tileW));
}

}  // namespace sightline::gui
