#pragma once
// Keyboard driving: arrows / WASD press-and-hold become operator commands sent
// at the control rate while held (and one zero on release); space toggles the
// e-stop, and the drive keys held at that moment stop counting until they are
// released and pressed again (deadman re-arm: releasing the e-stop with a key
// still down never drives off); 1/2/3 ask for manual / assisted / autonomous. Installed as an application-wide event filter, but it leaves keys to
// text and number entry widgets that have focus (except the e-stop key).
#include <set>

#include <QObject>
#include <QTimer>

#include "sightline/common/types.hpp"
#include "sightline/control/arbiter.hpp"
#include "sightline/widgets/metatypes.hpp"

namespace sightline::gui {

class TeleopKeys : public QObject {
  Q_OBJECT
 public:
  explicit TeleopKeys(QObject* parent = nullptr);
  void setSpeeds(double v_mps, double w_radps);
  void setRate(double hz);
  Twist currentCommand() const;  // from the keys held now
  bool anyHeld() const { return !held_.empty(); }

  // Key handling, callable directly (tests) or through the event filter.
  bool handleKey(int key, bool pressed, bool autoRepeat);

 signals:
  void operatorCommand(const sightline::Twist& t);
  void estopToggleRequested();
  void modeRequested(sightline::DriveMode m);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void tick();
  std::set<int> held_;
  std::set<int> ignored_;  // held across an e-stop toggle: dead until released
  QTimer timer_;
  double v_ = 0.3, w_ = 1.0;
};

}  // namespace sightline::gui
