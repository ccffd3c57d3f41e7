#pragma once
// Pane 3: the chosen planner seen from above: Clarke's virtual force field
// (seed 003, ch. 8: per-bearing sums of I/d³, the resultant arrow) and the
// planner's own internals — the map's forces, Li's gaps and waypoint, or the
// polar histogram's sectors — with the planner's command and the command
// actually sent, as predicted paths.
#include <functional>
#include <memory>
#include <vector>

#include <QPainter>
#include <QWidget>

#include "sightline/common/types.hpp"
#include "sightline/geometry/ground_model.hpp"
#include "sightline/pipeline/frame_result.hpp"

namespace sightline::gui {

class ForcePane : public QWidget {
  Q_OBJECT
 public:
  explicit ForcePane(QWidget* parent = nullptr);
  ~ForcePane() override;
  void setCamera(const CameraModel& camera);
  void showResult(const FrameResultPtr& r);
  // What the arbiter sent last (drawn next to the planner's wish).
  void setSentCommand(const Twist& cmd, const QString& reason);
  // Per-bearing force sums of the last frame, left (+bearing) to right; for tests.
  const std::vector<double>& bearingForces() const { return bins_; }
  QSize sizeHint() const override { return {480, 360}; }
  QSize minimumSizeHint() const override { return {200, 150}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  void accumulate(const FrameResult& r);
  void drawPlannerInternals(QPainter& p, const std::function<QPointF(double, double)>& toW) const;
  void drawTitle(QPainter& p) const;
  void drawRingsAndSpokes(QPainter& p, const std::function<QPointF(double, double)>& toW, const QPointF& origin,
                          double scale) const;
  void drawCommands(QPainter& p, const std::function<QPointF(double, double)>& toW, const QPointF& origin) const;
  void drawLegend(QPainter& p) const;
  std::unique_ptr<AnalyticGroundModel> ground_;
  FrameResultPtr result_;
  std::vector<double> bins_;
  double binMin_rad_ = -0.6, binMax_rad_ = 0.6;
  Twist sent_;
  QString sentReason_;
};

}  // namespace sightline::gui
