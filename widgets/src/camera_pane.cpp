#include "sightline/widgets/camera_pane.hpp"

#include <QPainter>
#include <QPainterPath>

#include "sightline/geometry/ground_model.hpp"
#include "sightline/widgets/image_convert.hpp"

namespace sightline::gui {

CameraPane::CameraPane(QWidget* parent) : ImagePane(tr("Camera"), parent) {
  setObjectName("camera");
  // Takes the keyboard focus so driving keys are not eaten by a parameter spin box.
  setFocusPolicy(Qt::StrongFocus);
}

void CameraPane::setCamera(const CameraModel& camera) {
  const AnalyticGroundModel ground(camera);
  horizon_ = ground.horizonRow();
  update();
}

void CameraPane::showResult(const FrameResultPtr& r) {
  if (!r) return;
  result_ = r;
  setImage(matToQImage(r->frame.image));
}

void CameraPane::paintOverlay(QPainter& p) {
  if (!result_) return;
  const int h = image().height();
  // Horizon: the first row of each column that sees the floor.
  if (!horizon_.empty() && static_cast<int>(horizon_.size()) == image().width()) {
    QPainterPath path;
    bool open = false;
    for (size_t c = 0; c < horizon_.size(); ++c) {
      if (horizon_[c] >= h) {
        open = false;
        continue;
      }
      const QPointF pt(c + 0.5, horizon_[c]);
      if (!open) path.moveTo(pt);
      else path.lineTo(pt);
      open = true;
    }
    p.setPen(QPen(QColor(80, 200, 255, 220), 1.5, Qt::DashLine));
    p.drawPath(path);
  }
  // Contacts: one dot per column that hit an obstacle, coloured by range.
  const auto& contacts = result_->seg.contacts;
  p.setPen(Qt::NoPen);
  for (const auto& c : contacts) {
    if (!c.hit) continue;
    p.setBrush(rangeColour(c.range_m(), far_m_));
    p.drawEllipse(QPointF(c.column + 0.5, c.row + 0.5), 2.2, 2.2);
  }
  // Range labels: at most one every ~1/8 of the width, at the nearest hit of that band.
  const int band = std::max(1, image().width() / 8);
  QFont f = p.font();
  f.setPixelSize(std::max(10, image().height() / 30));
  f.setBold(true);
  p.setFont(f);
  for (int b0 = 0; b0 < image().width(); b0 += band) {
    const FloorContact* best = nullptr;
    for (const auto& c : contacts)
      if (c.hit && c.column >= b0 && c.column < b0 + band && (!best || c.range_m() < best->range_m())) best = &c;
    if (!best) continue;
    const QString txt = QString::number(best->range_m(), 'f', 2) + " m";
    const QPointF at(best->column, best->row - 6);
    const QRectF box = QFontMetricsF(f).boundingRect(txt).translated(at).adjusted(-3, -1, 3, 1);
    p.setBrush(QColor(0, 0, 0, 160));
    p.drawRoundedRect(box, 3, 3);
    p.setPen(rangeColour(best->range_m(), far_m_));
    p.drawText(at, txt);
    p.setPen(Qt::NoPen);
  }
}

void CameraPane::setEstop(bool on) {
  if (on == estop_) return;
  estop_ = on;
  update();
}

void CameraPane::paintDecorations(QPainter& p) {
  if (estop_) {
    const QRectF ir = imageRect();
    p.setPen(QPen(QColor(230, 30, 30), 5));
    p.setBrush(Qt::NoBrush);
    p.drawRect(ir.adjusted(2, 2, -2, -2));
    QFont f = font();
    f.setBold(true);
    f.setPixelSize(22);
    p.setFont(f);
    const QRectF banner(ir.center().x() - 120, ir.top() + 12, 240, 34);
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(200, 20, 20, 220));
    p.drawRoundedRect(banner, 5, 5);
    p.setPen(Qt::white);
    p.drawText(banner, Qt::AlignCenter, tr("E-STOP"));
    p.setFont(font());
  }
  if (!result_) return;
  p.setPen(QColor(200, 200, 210));
  const QString info = tr("frame %1  ·  dropped %2").arg(result_->frame.seq).arg(result_->sourceDropped);
  p.drawText(QRect(0, 0, width() - 8, kTitleHeight), Qt::AlignVCenter | Qt::AlignRight, info);
}

}  // namespace sightline::gui
