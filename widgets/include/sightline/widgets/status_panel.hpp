#pragma once
// Fills a QStatusBar with permanent fields: frame rate, per-stage milliseconds,
// mode, e-stop, link state and simulator collisions. Temporary messages
// (preset errors, screenshot paths) use the bar's own message area.
#include <deque>

#include <QObject>
#include <QStringList>

#include "sightline/control/arbiter.hpp"
#include "sightline/pipeline/frame_result.hpp"
#include "sightline/robot/robot_link.hpp"

class QStatusBar;
class QLabel;

namespace sightline::gui {

class StatusPanel : public QObject {
  Q_OBJECT
 public:
  explicit StatusPanel(QStatusBar* bar);
  void showResult(const FrameResult& r);
  void setMode(DriveMode m);
  void setEstop(bool on);
  void setLink(const RobotStatus& s, const QString& description = {});
  void setCollisions(int n, double simTime_s = 0);  // n < 0 hides (not a simulator)
  double frameRate_hz() const { return fps_; }
  QString stageText() const;
  // "BUMP" / "STALL" (or both) while the robot reports them; empty otherwise.
  QString badgeText() const;

 public slots:
  void showMessage(const QString& text, int timeout_ms = 6000);

 private:
  QStatusBar* bar_;
  QLabel *fps_l_, *stages_l_, *mode_l_, *estop_l_, *link_l_, *badge_l_, *coll_l_;
  std::deque<double> times_;
  // The stages the label lists: a stage joins once it takes >= 0.5 ms and
  // stays while the pipeline reports it, so the list does not change frame to frame.
  QStringList shownStages_;
  double fps_ = 0;
};

}  // namespace sightline::gui
