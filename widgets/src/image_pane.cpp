#include "sightline/widgets/image_pane.hpp"

#include <QPainter>

namespace sightline::gui {

ImagePane::ImagePane(const QString& title, QWidget* parent)
    : QWidget(parent), title_(title), placeholder_(tr("waiting for frames…")) {
  setAttribute(Qt::WA_OpaquePaintEvent);
  setMinimumSize(minimumSizeHint());
}

void ImagePane::setImage(QImage img) {
  image_ = std::move(img);
  update();
}

void ImagePane::setPlaceholder(const QString& text) {
  placeholder_ = text;
  update();
}

QRectF ImagePane::imageRect() const {
  const QRectF area(0, kTitleHeight, width(), height() - kTitleHeight);
  if (image_.isNull() || area.width() <= 0 || area.height() <= 0) return area;
  const double s = std::min(area.width() / image_.width(), area.height() / image_.height());
  const QSizeF sz(image_.width() * s, image_.height() * s);
  return QRectF(area.center().x() - sz.width() / 2, area.center().y() - sz.height() / 2, sz.width(), sz.height());
}

void ImagePane::paintOverlay(QPainter&) {}
void ImagePane::paintDecorations(QPainter&) {}

void ImagePane::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(24, 26, 30));
  p.fillRect(QRect(0, 0, width(), kTitleHeight), QColor(44, 48, 56));
  p.setPen(QColor(230, 232, 236));
  QFont f = font();
  f.setBold(true);
  p.setFont(f);
  p.drawText(QRect(8, 0, width() - 16, kTitleHeight), Qt::AlignVCenter | Qt::AlignLeft, title_);
  p.setFont(font());
  if (image_.isNull()) {
    p.setPen(QColor(160, 160, 170));
    p.drawText(rect().adjusted(0, kTitleHeight, 0, 0), Qt::AlignCenter, placeholder_);
    paintDecorations(p);
    return;
  }
  const QRectF r = imageRect();
  p.setRenderHint(QPainter::SmoothPixmapTransform);
  p.drawImage(r, image_);
  p.save();
  p.setRenderHint(QPainter::Antialiasing);
  p.translate(r.topLeft());
  p.scale(r.width() / image_.width(), r.height() / image_.height());
  paintOverlay(p);
  p.restore();
  p.setRenderHint(QPainter::Antialiasing);
  paintDecorations(p);
}

}  // namespace sightline::gui
