#include "sightline/widgets/force_pane.hpp"

#include <algorithm>
#include <cmath>

#include <QPainter>
#include <QPainterPath>

namespace sightline::gui {

namespace {
constexpr int kBins = 72;
constexpr double kViewRange_m = 2.5;  // metres from the robot to the top edge of the plot
constexpr int kTitle = 20;

// Path of a constant (v, w) for `t_s` seconds from the origin, in the robot frame.
std::vector<QPointF> arcPath(const Twist& c, double t_s) {
  std::vector<QPointF> pts;
  double x = 0, y = 0, th = 0;
  const int n = 40;
  const double dt = t_s / n;
  pts.emplace_back(0, 0);
  for (int i = 0; i < n; ++i) {
    x += c.v_mps * std::cos(th) * dt;
    y += c.v_mps * std::sin(th) * dt;
    th += c.w_radps * dt;
    pts.emplace_back(x, y);
  }
  return pts;
}
}  // namespace

ForcePane::ForcePane(QWidget* parent) : QWidget(parent) {
  setObjectName("force");
  setMinimumSize(minimumSizeHint());
}
ForcePane::~ForcePane() = default;

void ForcePane::setCamera(const CameraModel& camera) {
  ground_ = std::make_unique<AnalyticGroundModel>(camera);
  // Bearing span of the floor the camera sees (corners of the bottom row and the horizon).
  double lo = 0, hi = 0;
  for (int u : {0, camera.width - 1})
    for (int v = camera.height - 1; v >= 0; v -= 8)
      if (ground_->seesFloor(u, v)) {
        const double b = ground_->floorAtPixel(u, v).bearing_rad();
        lo = std::min(lo, b);
        hi = std::max(hi, b);
      }
  binMin_rad_ = lo < 0 ? lo : -0.6;
  binMax_rad_ = hi > 0 ? hi : 0.6;
  bins_.assign(kBins, 0.0);
}

void ForcePane::accumulate(const FrameResult& r) {
  bins_.assign(kBins, 0.0);
  const cv::Mat1f& I = r.seg.intensity;
  if (!ground_ || I.empty() || I.cols != ground_->width() || I.rows != ground_->height()) return;
  const double span = binMax_rad_ - binMin_rad_;
  // Clarke ch. 8: each floor pixel pushes with its intensity over the cube of its distance.
  for (int v = 0; v < I.rows; ++v) {
    const float* row = I.ptr<float>(v);
    for (int u = 0; u < I.cols; ++u) {
      if (row[u] <= 0.02f || !ground_->seesFloor(u, v)) continue;
      const FloorPoint fp = ground_->floorAtPixel(u, v);
      const double d = std::max(0.1, fp.range_m());
      const int b = std::clamp(static_cast<int>((fp.bearing_rad() - binMin_rad_) / span * kBins), 0, kBins - 1);
      bins_[static_cast<size_t>(b)] += row[u] / (d * d * d);
    }
  }
}

void ForcePane::showResult(const FrameResultPtr& r) {
  if (!r) return;
  result_ = r;
  accumulate(*r);
  update();
}

void ForcePane::setSentCommand(const Twist& cmd, const QString& reason) {
  sent_ = cmd;
  sentReason_ = reason;
  update();
}

// What the chosen planner reasoned with: the map's forces (force field), the
// gaps and the waypoint (Li et al.), the polar sectors (Bonin-Font & Ortiz).
void ForcePane::drawPlannerInternals(QPainter& p, const std::function<QPointF(double, double)>& toW) const {
  const PlannerOutput& pl = result_->planner;
  p.save();
  // Polar sectors: wedges out to the nearest obstacle, green free / red forbidden.
  const double scale = std::hypot(toW(1, 0).x() - toW(0, 0).x(), toW(1, 0).y() - toW(0, 0).y());
  const QPointF o = toW(0, 0);
  for (const PlannerSector& sec : pl.sectors) {
    QPainterPath wedge;
    wedge.moveTo(o);
    const double r = std::min(sec.range_m, kViewRange_m) * scale;
    // Qt angles: degrees counter-clockwise from +x of the widget; robot bearing 0 points up (+90 deg).
    wedge.arcTo(QRectF(o.x() - r, o.y() - r, 2 * r, 2 * r), 90.0 + sec.from_rad * 180.0 / M_PI,
                (sec.to_rad - sec.from_rad) * 180.0 / M_PI);
    wedge.closeSubpath();
    p.setPen(Qt::NoPen);
    p.setBrush(sec.free ? QColor(60, 200, 90, 60) : QColor(220, 60, 60, 50));
    p.drawPath(wedge);
  }
  // Force field: the local map's per-bearing pushes (what left the view included).
  double maxF = 0;
  for (const PlannerForce& f : pl.forces) maxF = std::max(maxF, f.magnitude);
  for (const PlannerForce& f : pl.forces) {
    const double t = maxF > 0 ? std::log1p(9 * f.magnitude / maxF) / std::log(10.0) : 0;
    const double len = 0.2 + t * 0.8;
    p.setPen(QPen(QColor(120, 220, 255, 170), 2, Qt::SolidLine, Qt::RoundCap));
    p.drawLine(toW(0.15 * std::cos(f.bearing_rad), 0.15 * std::sin(f.bearing_rad)),
               toW(len * std::cos(f.bearing_rad), len * std::sin(f.bearing_rad)));
  }
  // Gaps at the first obstacle's depth, and the waypoint.
  for (const PlannerGap& g : pl.gaps) {
    const QPointF a = toW(g.depth_m, g.depth_m * std::tan(g.leftBearing_rad));
    const QPointF b = toW(g.depth_m, g.depth_m * std::tan(g.rightBearing_rad));
    p.setPen(QPen(g.chosen ? QColor(80, 230, 120) : g.passable ? QColor(90, 170, 255) : QColor(140, 140, 150), g.chosen ? 4 : 2));
    p.drawLine(a, b);
  }
  if (pl.waypoint) {
    const QPointF w = toW(pl.waypoint->x_m, pl.waypoint->y_m);
    p.setPen(QPen(QColor(80, 230, 120), 2));
    p.setBrush(QColor(80, 230, 120));
    p.drawEllipse(w, 5, 5);
    p.setPen(QPen(QColor(80, 230, 120), 1.5, Qt::DashLine));
    p.drawLine(o, w);
  }
  p.restore();
}

void ForcePane::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), QColor(24, 26, 30));
  drawTitle(p);
  // Robot frame -> widget: forward is up, left is left; robot near the bottom centre.
  const QRectF area(0, kTitle, width(), height() - kTitle);
  // Leave room behind the robot: a repulsive resultant from obstacles ahead points backwards.
  const double scale = (area.height() - 10) / (kViewRange_m + 0.6);  // px per metre
  const QPointF origin(area.center().x(), area.bottom() - 0.55 * scale);
  auto toW = [&](double x_m, double y_m) { return QPointF(origin.x() - y_m * scale, origin.y() - x_m * scale); };
  drawRingsAndSpokes(p, toW, origin, scale);
  if (result_) drawPlannerInternals(p, toW);
  // Robot footprint.
  p.setPen(QPen(QColor(220, 220, 230), 1.5));
  p.setBrush(QColor(60, 64, 74));
  p.drawEllipse(origin, 0.12 * scale, 0.12 * scale);
  p.drawLine(origin, toW(0.12, 0));
  if (result_) drawCommands(p, toW, origin);
  drawLegend(p);
}

void ForcePane::drawTitle(QPainter& p) const {
  p.fillRect(QRect(0, 0, width(), kTitle), QColor(44, 48, 56));
  QFont bold = font();
  bold.setBold(true);
  p.setFont(bold);
  p.setPen(QColor(230, 232, 236));
  const QString title = result_ ? tr("Planner: %1 — %2")
                                      .arg(QString::fromStdString(result_->planner.planner))
                                      .arg(QString::fromStdString(result_->planner.state))
                                : tr("Planner");
  p.drawText(QRect(8, 0, width() - 16, kTitle), Qt::AlignVCenter | Qt::AlignLeft, title);
  p.setFont(font());
}

void ForcePane::drawRingsAndSpokes(QPainter& p, const std::function<QPointF(double, double)>& toW,
                                   const QPointF& origin, double scale) const {
  // Range rings every 0.5 m.
  p.setPen(QPen(QColor(70, 75, 85), 1));
  p.setBrush(Qt::NoBrush);
  for (double r = 0.5; r <= kViewRange_m + 1e-9; r += 0.5) {
    p.drawEllipse(origin, r * scale, r * scale);
    p.drawText(toW(r, 0) + QPointF(3, -2), QString::number(r, 'g', 2) + " m");
  }
  // Field of view edges.
  p.setPen(QPen(QColor(90, 95, 105), 1, Qt::DotLine));
  for (double b : {binMin_rad_, binMax_rad_})
    p.drawLine(origin, toW(kViewRange_m * std::cos(b), kViewRange_m * std::sin(b)));

  // Per-bearing force spokes, log-compressed so that far weak forces stay visible.
  const double maxF = bins_.empty() ? 0 : *std::max_element(bins_.begin(), bins_.end());
  if (maxF <= 0) return;
  const double span = binMax_rad_ - binMin_rad_;
  for (size_t i = 0; i < bins_.size(); ++i) {
    if (bins_[i] <= 0) continue;
    const double t = std::log1p(9 * bins_[i] / maxF) / std::log(10.0);  // 0..1
    const double b = binMin_rad_ + (i + 0.5) * span / bins_.size();
    const double len = 0.25 + t * (kViewRange_m - 0.35);
    QColor col = QColor::fromHsvF(0.08 * (1 - t), 0.85, 0.5 + 0.5 * t);
    col.setAlpha(150);
    p.setPen(QPen(col, 2, Qt::SolidLine, Qt::RoundCap));
    // Spoke from the robot toward the obstacle bearing; length says how hard it pushes back.
    p.drawLine(toW(0.2 * std::cos(b), 0.2 * std::sin(b)), toW(len * std::cos(b), len * std::sin(b)));
  }
}

void ForcePane::drawCommands(QPainter& p, const std::function<QPointF(double, double)>& toW,
                             const QPointF& origin) const {
  auto drawPath = [&](const Twist& c, const QColor& col, Qt::PenStyle st) {
    const auto pts = arcPath(c, 2.0);
    QPainterPath path;
    path.moveTo(toW(pts[0].x(), pts[0].y()));
    for (size_t i = 1; i < pts.size(); ++i) path.lineTo(toW(pts[i].x(), pts[i].y()));
    p.setPen(QPen(col, 2.5, st, Qt::RoundCap));
    p.setBrush(Qt::NoBrush);
    p.drawPath(path);
  };
  drawPath(result_->plannerCommand, QColor(90, 170, 255), Qt::SolidLine);
  drawPath(sent_, QColor(255, 255, 255), Qt::DashLine);
  // Resultant force arrow (repulsive, robot frame), log-scaled length.
  const double fx = result_->force.fx, fy = result_->force.fy;
  const double mag = std::hypot(fx, fy);
  if (mag <= 1e-9) return;
  const double len = std::min(1.5, 0.2 + 0.25 * std::log1p(mag));
  const QPointF tip = toW(len * fx / mag, len * fy / mag);
  p.setPen(QPen(QColor(255, 80, 200), 3.5, Qt::SolidLine, Qt::RoundCap));
  p.drawLine(origin, tip);
  const double a = std::atan2(tip.y() - origin.y(), tip.x() - origin.x());
  QPolygonF head;
  head << tip << tip - QPointF(12 * std::cos(a - 0.4), 12 * std::sin(a - 0.4))
       << tip - QPointF(12 * std::cos(a + 0.4), 12 * std::sin(a + 0.4));
  p.setBrush(QColor(255, 80, 200));
  p.drawPolygon(head);
}

void ForcePane::drawLegend(QPainter& p) const {
  // Legend and figures.
  p.setPen(QColor(215, 218, 225));
  const int lh = fontMetrics().height();
  QStringList lines;
  if (result_) {
    lines << tr("|F| %1   nearest %2")
                 .arg(result_->force.magnitude(), 0, 'g', 3)
                 .arg(result_->force.nearestObstacle_m > 0 ? QString::number(result_->force.nearestObstacle_m, 'f', 2) + " m"
                                                           : tr("none"));
    lines << tr("planner v %1 m/s  ω %2 rad/s")
                 .arg(result_->plannerCommand.v_mps, 0, 'f', 2)
                 .arg(result_->plannerCommand.w_radps, 0, 'f', 2);
    // brakeScale is the factor assisted mode leaves of the operator's speed (1 = no braking).
    lines << tr("free ahead %1 m  assisted speed ×%2")
                 .arg(result_->planner.clearAhead_m, 0, 'f', 2)
                 .arg(result_->brakeScale, 0, 'f', 2);
  }
  lines << tr("sent v %1 m/s  ω %2 rad/s  (%3)").arg(sent_.v_mps, 0, 'f', 2).arg(sent_.w_radps, 0, 'f', 2).arg(sentReason_);
  for (int i = 0; i < lines.size(); ++i) p.drawText(QPointF(8, kTitle + 4 + lh * (i + 1)), lines[i]);
  const int lx = width() - 150;
  int textRight = 0;
  for (const auto& l : lines) textRight = std::max(textRight, 8 + fontMetrics().horizontalAdvance(l));
  // The legend sits beside the figures when they leave room, else below them.
  int ly = textRight + 12 <= lx ? kTitle + 4 + lh : kTitle + 4 + lh * (static_cast<int>(lines.size()) + 2);
  auto key = [&](const QColor& c, Qt::PenStyle st, const QString& text) {
    p.setPen(QPen(c, 2.5, st));
    p.drawLine(QPointF(lx, ly - lh / 3.0), QPointF(lx + 22, ly - lh / 3.0));
    p.setPen(QColor(215, 218, 225));
    p.drawText(QPointF(lx + 28, ly), text);
    ly += lh;
  };
  key(QColor(255, 80, 200), Qt::SolidLine, tr("resultant force"));
  if (result_ && !result_->planner.forces.empty()) key(QColor(120, 220, 255), Qt::SolidLine, tr("map force"));
  if (result_ && !result_->planner.gaps.empty()) key(QColor(80, 230, 120), Qt::SolidLine, tr("chosen gap"));
  if (result_ && !result_->planner.sectors.empty()) key(QColor(60, 200, 90), Qt::SolidLine, tr("free sector"));
  key(QColor(255, 150, 40), Qt::SolidLine, tr("force per bearing"));
  key(QColor(90, 170, 255), Qt::SolidLine, tr("planner path 2 s"));
  key(QColor(255, 255, 255), Qt::DashLine, tr("sent path 2 s"));
}

}  // namespace sightline::gui
