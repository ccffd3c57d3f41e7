#include "sightline/widgets/segmentation_pane.hpp"

#include <QComboBox>
#include <QPainter>

#include "sightline/perception/detector_registry.hpp"
#include "sightline/widgets/comparison_figure.hpp"
#include "sightline/widgets/image_convert.hpp"

namespace sightline::gui {

SegmentationPane::SegmentationPane(QWidget* parent) : ImagePane(tr("Segmentation"), parent) {
  setObjectName("segmentation");
  selector_ = new QComboBox(this);
  selector_->setObjectName("segmentationView");
  selector_->setToolTip(tr("What to show: the fused obstacle mask, the fused intensity, or one detector's evidence"));
  selector_->addItem(tr("Obstacle mask (fused)"), QString(kMask));
  selector_->addItem(tr("Fused intensity"), QString(kIntensity));
  selector_->setFocusPolicy(Qt::ClickFocus);
  connect(selector_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int) {
    rebuild();
    emit viewChanged(currentView());
  });
}

QStringList SegmentationPane::viewIds() const {
  QStringList ids;
  for (int i = 0; i < selector_->count(); ++i) ids << selector_->itemData(i).toString();
  return ids;
}

QString SegmentationPane::currentView() const { return selector_->currentData().toString(); }

bool SegmentationPane::setView(const QString& id) {
  const int i = selector_->findData(id);
  if (i < 0) return false;
  selector_->setCurrentIndex(i);
  return true;
}

void SegmentationPane::resizeEvent(QResizeEvent* e) {
  ImagePane::resizeEvent(e);
  const int w = std::min(220, width() / 2);
  selector_->setGeometry(width() - w - 2, 0, w, kTitleHeight);
}

QString SegmentationPane::viewLabel(const QString& id) const {
  const int i = selector_->findData(id);
  return i < 0 ? QString() : selector_->itemText(i);
}

void SegmentationPane::syncSelector(const FrameResult& r) {
  QStringList detectors = allDetectorIds(r), enabled;
  for (const auto& d : detectors)
    if (detectorEnabled(r, d)) enabled << d;
  if (detectors == detectors_ && enabled == enabled_) return;
  const QString keep = currentView();
  const QSignalBlocker block(selector_);
  if (detectors != detectors_) {
    while (selector_->count() > 2) selector_->removeItem(2);
    for (const auto& d : detectors) selector_->addItem(QString(), d);
  }
  detectors_ = detectors;
  enabled_ = enabled;
  for (int i = 2; i < selector_->count(); ++i) {
    const QString d = selector_->itemData(i).toString();
    const QString title = detectorTitle(d.toStdString());
    selector_->setItemText(i, enabled.contains(d) ? tr("Evidence: %1").arg(title) : tr("Evidence: %1 (off)").arg(title));
  }
  const int i = selector_->findData(keep);
  selector_->setCurrentIndex(i >= 0 ? i : 0);
}

void SegmentationPane::showResult(const FrameResultPtr& r) {
  if (!r) return;
  result_ = r;
  syncSelector(*r);
  rebuild();
}

void SegmentationPane::rebuild() {
  if (!result_) return;
  const QString view = currentView();
  disabledNotice_ = false;
  if (view == kIntensity) {
    setImage(evidenceToQImage(result_->seg.intensity));
    return;
  }
  if (view != kMask) {
    for (const auto& [name, ev] : result_->seg.evidence)
      if (QString::fromStdString(name) == view && !ev.map.empty()) {
        setImage(evidenceToQImage(ev.map));
        return;
      }
    // Not run on this frame: say so rather than keep a stale picture.
    disabledNotice_ = true;
    const DetectorInfo* d = findDetector(view.toStdString());
    const QString key = d ? QString::fromStdString(d->enableKey()) : view + ".enabled";
    setPlaceholder(tr("The \"%1\" detector is not enabled.\nTurn on \"%2\" in Parameters to see its evidence.")
                       .arg(view, key));
    setImage(QImage());
    return;
  }
  setImage(maskOverlayQImage(result_->frame.image, result_->seg.obstacleMask));
}

void SegmentationPane::paintDecorations(QPainter& p) {
  if (image().isNull() || currentView() == kMask) return;
  // Colour bar legend for evidence views.
  const QRectF ir = imageRect();
  const QRectF bar(ir.left() + 8, ir.bottom() - 18, std::min(160.0, ir.width() / 3), 10);
  for (int i = 0; i < bar.width(); ++i)
    p.fillRect(QRectF(bar.left() + i, bar.top(), 1, bar.height()), evidenceColour(i / bar.width()));
  p.setPen(Qt::white);
  p.drawText(QPointF(bar.left(), bar.top() - 3), tr("floor 0"));
  p.drawText(QPointF(bar.right() - 48, bar.top() - 3), tr("1 obstacle"));
}

}  // namespace sightline::gui
