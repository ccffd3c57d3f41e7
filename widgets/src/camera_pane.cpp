#include "sightline/widgets/camera_pane.hpp"

#include <algorithm>
#include <cmath>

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
  horizon_ = makeGroundModel(camera)->horizonRow();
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
  std::vector<QRectF> placed = paintLiOverlay(p, result_->seg);  // range labels keep clear of Li's
  // Range labels: at most one every ~1/8 of the width, at the nearest hit of that
  // band; a label that would overlap one already placed moves up once, else is dropped.
  const int band = std::max(1, image().width() / 8);
  QFont f = p.font();
  f.setPixelSize(std::max(10, image().height() / 30));
  f.setBold(true);
  p.setFont(f);
  const QFontMetricsF fm(f);
  std::vector<double> placedRange(placed.size(), -1.0);
  auto overlaps = [&placed](const QRectF& r) {
    for (const auto& q : placed)
      if (q.intersects(r)) return true;
    return false;
  };
  // The same range already labelled close by (one obstacle spanning two bands): say it once.
  auto repeats = [&](const QRectF& r, double range) {
    for (size_t i = 0; i < placed.size(); ++i)
      if (std::abs(placedRange[i] - range) < 0.005 && std::abs(placed[i].center().x() - r.center().x()) < 2 * r.width())
        return true;
    return false;
  };
  // Nearest bands first, so the labels that matter most win the space.
  std::vector<const FloorContact*> best;
  for (int b0 = 0; b0 < image().width(); b0 += band) {
    const FloorContact* b = nullptr;
    for (const auto& c : contacts)
      if (c.hit && c.column >= b0 && c.column < b0 + band && (!b || c.range_m() < b->range_m())) b = &c;
    if (b) best.push_back(b);
  }
  std::sort(best.begin(), best.end(), [](auto* a, auto* b) { return a->range_m() < b->range_m(); });
  for (const FloorContact* c : best) {
    const QString txt = QString::number(c->range_m(), 'f', 2) + " m";
    const double tw = fm.horizontalAdvance(txt);
    QPointF at(std::clamp(c->column - tw / 2, 2.0, image().width() - tw - 2.0), std::max(fm.ascent() + 2, c->row - 6.0));
    QRectF box = QRectF(at.x(), at.y() - fm.ascent(), tw, fm.height()).adjusted(-3, -1, 3, 1);
    if (repeats(box, c->range_m())) continue;
    if (overlaps(box)) {
      const double up = box.height() + 2;
      box.translate(0, -up);
      at.ry() -= up;
      if (box.top() < 0 || overlaps(box)) continue;
    }
    placed.push_back(box);
    placedRange.push_back(c->range_m());
    p.setBrush(QColor(0, 0, 0, 170));
    p.drawRoundedRect(box, 3, 3);
    p.setPen(rangeColour(c->range_m(), far_m_));
    p.drawText(at, txt);
    p.setPen(Qt::NoPen);
  }
}

std::vector<QRectF> CameraPane::paintLiOverlay(QPainter& p, const SegmentationResult& seg) {
  std::vector<QRectF> labels;
  const QRectF bounds(0, 0, image().width(), image().height());
  // Hough wall lines (Li et al. §II.5): magenta, solid where both ends see the floor.
  for (const WallLine& l : seg.lines) {
    const QLineF line(QPointF(l.a.x, l.a.y), QPointF(l.b.x, l.b.y));
    if (!std::isfinite(line.x1()) || !std::isfinite(line.y2())) continue;
    p.setPen(QPen(QColor(255, 60, 220, 230), 2.0, l.onFloor ? Qt::SolidLine : Qt::DashLine, Qt::RoundCap));
    p.drawLine(line);
  }
  // Obstacle boxes (Li et al. §II): the box and its bottom mid-point, the obstacle's image coordinate.
  QFont f = p.font();
  f.setPixelSize(std::max(9, image().height() / 36));
  p.setFont(f);
  const QFontMetricsF fm(f);
  for (const ObstacleBox& b : seg.boxes) {
    const QRectF r = QRectF(b.box.x, b.box.y, b.box.width, b.box.height).intersected(bounds);
    if (r.isEmpty()) continue;
    const QColor c(255, 200, 40);
    p.setBrush(Qt::NoBrush);
    p.setPen(QPen(c, 1.5));
    p.drawRect(r);
    p.setPen(Qt::NoPen);
    p.setBrush(c);
    p.drawEllipse(QPointF(b.bottomMid.x + 0.5, b.bottomMid.y + 0.5), 3, 3);
    if (b.onFloor) {
      const QString txt = tr("Li %1 m").arg(b.floor.range_m(), 0, 'f', 2);
      const QPointF at(r.left() + 2, std::max(fm.ascent(), r.top() - 3));
      p.setBrush(QColor(0, 0, 0, 150));
      labels.emplace_back(at.x() - 1, at.y() - fm.ascent(), fm.horizontalAdvance(txt) + 2, fm.height());
      p.drawRect(labels.back());
      p.setPen(c);
      p.drawText(at, txt);
      p.setPen(Qt::NoPen);
    }
  }
  return labels;
}

void CameraPane::paintDecorations(QPainter& p) {
  if (result_ && (!result_->seg.boxes.empty() || !result_->seg.lines.empty())) {
    // Legend of the Li overlay, top left of the image (above the horizon, away from the range labels).
    const QRectF ir = imageRect();
    const QRectF box(ir.left() + 6, ir.top() + 6, 250, 18);
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(0, 0, 0, 160));
    p.drawRoundedRect(box, 3, 3);
    p.setPen(QPen(QColor(255, 200, 40), 1.5));
    p.setBrush(Qt::NoBrush);
    p.drawRect(QRectF(box.left() + 6, box.top() + 4, 12, 10));
    p.setPen(QColor(230, 232, 236));
    p.drawText(QPointF(box.left() + 24, box.bottom() - 4),
               tr("Li box %1").arg(result_->seg.boxes.size()));
    p.setPen(QPen(QColor(255, 60, 220), 2));
    p.drawLine(QPointF(box.left() + 110, box.center().y()), QPointF(box.left() + 130, box.center().y()));
    p.setPen(QColor(230, 232, 236));
    p.drawText(QPointF(box.left() + 136, box.bottom() - 4), tr("wall line %1").arg(result_->seg.lines.size()));
  }
  paintEstopAndInfo(p);
}

void CameraPane::setEstop(bool on) {
  if (on == estop_) return;
  estop_ = on;
  update();
}

void CameraPane::paintEstopAndInfo(QPainter& p) {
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
