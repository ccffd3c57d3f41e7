#include "sightline/widgets/status_panel.hpp"

#include <algorithm>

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
  badge_l_ = make("status.badge", tr("The robot reports a bump or a stall"));
  badge_l_->setStyleSheet("QLabel{background:#c62828;color:white;font-weight:bold;}");
  badge_l_->hide();
  coll_l_ = make("status.collisions", tr("Collisions in the simulator"));
  fps_l_->setText(tr("— fps"));
  // Fixed widths: the fields right of them do not move as the digits change.
  fps_l_->setMinimumWidth(fps_l_->fontMetrics().horizontalAdvance(QStringLiteral("000.0 fps")) + 12);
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
  // The label names the stages that take time (>= 0.5 ms once) so it fits the
  // status bar with every detector on; the tooltip lists all of them. A listed
  // stage stays listed while the pipeline reports it (a stable layout).
  QStringList parts, all, reported;
  for (const auto& [name, ms] : r.timings_ms) {
    const QString n = QString::fromStdString(name);
    reported << n;
    if ((ms >= 0.5 || name == "total") && !shownStages_.contains(n)) shownStages_ << n;
  }
  for (int i = shownStages_.size() - 1; i >= 0; --i)
    if (!reported.contains(shownStages_[i])) shownStages_.removeAt(i);  // a detector switched off
  for (const auto& [name, ms] : r.timings_ms) {
    const QString item = QStringLiteral("%1 %2").arg(QString::fromStdString(name)).arg(ms, 0, 'f', 1);
    all << item;
    if (shownStages_.contains(QString::fromStdString(name))) parts << item;
  }
  stages_l_->setText(parts.isEmpty() ? tr("no timings") : parts.join(" · ") + " ms");
  // Only ever wider (else the status bar clips it, and shorter digits would shift the fields to its right).
  stages_l_->setMinimumWidth(std::max(stages_l_->minimumWidth(), stages_l_->sizeHint().width()));
  stages_l_->setToolTip(all.isEmpty() ? QString() : tr("per-stage time: %1 ms").arg(all.join(" · ")));
}

QString StatusPanel::stageText() const { return stages_l_->text(); }
QString StatusPanel::badgeText() const { return badge_l_->text().trimmed(); }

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
  link_l_->setText(t);
  QStringList badge;
  if (s.bumped) badge << tr("BUMP");
  if (s.stalled) badge << tr("STALL");
  badge_l_->setText(badge.isEmpty() ? QString() : " " + badge.join(" ") + " ");
  badge_l_->setVisible(!badge.isEmpty());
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
