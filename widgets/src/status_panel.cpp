#include "sightline/widgets/status_panel.hpp"

#include <QLabel>
#include <QStatusBar>

namespace sightline::gui {

StatusPanel::StatusPanel(QStatusBar* bar) : QObject(bar), bar_(bar) {
  auto make = [&](const char* name, const QString& tip) {
    auto* l = new QLabel(bar);
    l->setObjectName(name);
    l->setToolTip(tip);
    l->setContentsMargins(6, 0, 6, 0);
    bar->addPermanentWidget(l);
    return l;
  };
  fps_l_ = make("status.fps", tr("Frames processed per second"));
  stages_l_ = make("status.stages", tr("Milliseconds per pipeline stage (last frame)"));
  mode_l_ = make("status.mode", tr("Drive mode (1 manual, 2 assisted, 3 autonomous)"));
  estop_l_ = make("status.estop", tr("Emergency stop (space toggles)"));
  link_l_ = make("status.link", tr("Robot link state"));
  coll_l_ = make("status.collisions", tr("Collisions in the simulator"));
  fps_l_->setText(tr("— fps"));
  setEstop(false);
  setCollisions(-1);
  setLink(RobotStatus{});
}

void StatusPanel::showResult(const FrameResult& r) {
  const double t = r.processedAt_s;
  times_.push_back(t);
  while (times_.size() > 2 && times_.back() - times_.front() > 2.0) times_.pop_front();
  if (times_.size() >= 2 && times_.back() > times_.front())
    fps_ = (times_.size() - 1) / (times_.back() - times_.front());
  fps_l_->setText(tr("%1 fps").arg(fps_, 0, 'f', 1));
  // The label names the stages that take time (>= 0.5 ms) so it fits the status bar
  // with every detector on; the tooltip lists all of them.
  QStringList parts, all;
  for (const auto& [name, ms] : r.timings_ms) {
    const QString item = QStringLiteral("%1 %2").arg(QString::fromStdString(name)).arg(ms, 0, 'f', 1);
    all << item;
    if (ms >= 0.5 || name == "total") parts << item;
  }
  stages_l_->setText(parts.isEmpty() ? tr("no timings") : parts.join(" · ") + " ms");
  stages_l_->setMinimumWidth(stages_l_->sizeHint().width());  // else the status bar clips it
  stages_l_->setToolTip(all.isEmpty() ? QString() : tr("per-stage time: %1 ms").arg(all.join(" · ")));
}

QString StatusPanel::stageText() const { return stages_l_->text(); }

void StatusPanel::setMode(DriveMode m) { mode_l_->setText(tr("mode: %1").arg(QString::fromUtf8(toString(m)))); }

void StatusPanel::setEstop(bool on) {
  estop_l_->setText(on ? tr(" E-STOP ") : tr("e-stop off"));
  estop_l_->setStyleSheet(on ? "QLabel{background:#c62828;color:white;font-weight:bold;}" : "");
}

void StatusPanel::setLink(const RobotStatus& s, const QString& description) {
  link_l_->setToolTip(tr("Robot link: %1").arg(description.isEmpty() ? tr("none") : description));
  QString t = tr("link: %1").arg(QString::fromUtf8(toString(s.state)));
  if (s.state == LinkState::Connected && s.lastPacketAge_s >= 0) t += tr(" (%1 ms)").arg(s.lastPacketAge_s * 1e3, 0, 'f', 0);
  if (s.battery_v > 0) t += tr(" %1 V").arg(s.battery_v, 0, 'f', 1);
  if (s.bumped) t += tr(" BUMP");
  if (s.stalled) t += tr(" STALL");
  link_l_->setText(t);
  link_l_->setStyleSheet(s.state == LinkState::Lost ? "QLabel{color:#e06060;font-weight:bold;}" : "");
}

void StatusPanel::setCollisions(int n, double simTime_s) {
  coll_l_->setVisible(n >= 0);
  coll_l_->setText(tr("collisions: %1").arg(n));
  coll_l_->setToolTip(simTime_s > 0 ? tr("Collisions in the simulator (simulated time %1 s)").arg(simTime_s, 0, 'f', 1)
                                    : tr("Collisions in the simulator"));
  coll_l_->setStyleSheet(n > 0 ? "QLabel{color:#ff9040;font-weight:bold;}" : "");
}

void StatusPanel::showMessage(const QString& text, int timeout_ms) { bar_->showMessage(text, timeout_ms); }

}  // namespace sightline::gui
