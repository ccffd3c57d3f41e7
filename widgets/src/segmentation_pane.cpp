#include "sightline/widgets/segmentation_pane.hpp"

#include <QComboBox>
#include <QPainter>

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

void SegmentationPane::syncSelector(const QStringList& detectors) {
  if (detectors == detectors_) return;
  detectors_ = detectors;
  const QString keep = currentView();
  const QSignalBlocker block(selector_);
  while (selector_->count() > 2) selector_->removeItem(2);
  for (const auto& d : detectors) selector_->addItem(tr("Evidence: %1").arg(d), d);
  const int i = selector_->findData(keep);
  selector_->setCurrentIndex(i >= 0 ? i : 0);
}

void SegmentationPane::showResult(const FrameResultPtr& r) {
  if (!r) return;
  result_ = r;
  QStringList names;
  for (const auto& [name, ev] : r->seg.evidence) names << QString::fromStdString(name);
  syncSelector(names);
  rebuild();
}

void SegmentationPane::rebuild() {
  if (!result_) return;
  const QString view = currentView();
  if (view == kIntensity) {
    setImage(evidenceToQImage(result_->seg.intensity));
    return;
  }
  if (view != kMask) {
    for (const auto& [name, ev] : result_->seg.evidence)
      if (QString::fromStdString(name) == view) {
        setImage(evidenceToQImage(ev.map));
        return;
      }
  }
  // Mask view: the camera image, dimmed, obstacle tinted red and floor tinted green.
  QImage base = matToQImage(result_->frame.image).convertToFormat(QImage::Format_RGB32);
  const cv::Mat1b& mask = result_->seg.obstacleMask;
  if (base.isNull() || mask.empty() || mask.cols != base.width() || mask.rows != base.height()) {
    setImage(base);
    return;
  }
  for (int r = 0; r < mask.rows; ++r) {
    auto* px = reinterpret_cast<QRgb*>(base.scanLine(r));
    const uchar* m = mask.ptr<uchar>(r);
    for (int c = 0; c < mask.cols; ++c) {
      const int g = qGray(px[c]) / 2;
      px[c] = m[c] ? qRgb(std::min(255, 150 + g), g / 2, g / 2) : qRgb(g / 2, std::min(255, 90 + g), g / 2 + 20);
    }
  }
  setImage(base);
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
