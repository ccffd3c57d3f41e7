#pragma once
// The replay timeline, shown when the source is a recording: a slider that
// seeks, play / pause, step back / forward, speed (¼× … 4×, or as fast as the
// pipeline) and loop, with the frame, recorded time and an end notice. It
// drives the Qt-free ReplaySource; the pipeline re-runs each frame with the
// current sliders.
#include <QWidget>

class QCheckBox;
class QComboBox;
class QLabel;
class QSlider;
class QTimer;
class QToolButton;

namespace sightline::session {
class ReplaySource;
}

namespace sightline::gui {

class Timeline : public QWidget {
  Q_OBJECT
 public:
  explicit Timeline(session::ReplaySource& replay, QWidget* parent = nullptr);
  QSlider* slider() const { return slider_; }
  QToolButton* playButton() const { return play_; }
  QToolButton* stepBackButton() const { return back_; }
  QToolButton* stepForwardButton() const { return fwd_; }
  QComboBox* speedBox() const { return speed_; }
  QCheckBox* loopBox() const { return loop_; }
  QLabel* positionLabel() const { return label_; }

 public slots:
  void refresh();  // from the source's state (a 10 Hz timer calls it too)
  void togglePlay();

 private:
  session::ReplaySource& replay_;
  QSlider* slider_;
  QToolButton *play_, *back_, *fwd_;
  QComboBox* speed_;
  QCheckBox* loop_;
  QLabel* label_;
  QTimer* timer_;
};

}  // namespace sightline::gui
