#pragma once
// A non-modal notice strip across the top of the main window: errors of the
// frame source and the pipeline, start-up warnings (a default camera), the end
// of a recording. It stays until dismissed or replaced, unlike the status bar.
#include <QFrame>

class QLabel;
class QMainWindow;
class QToolBar;
class QToolButton;

namespace sightline::gui {

class Banner : public QFrame {
  Q_OBJECT
 public:
  enum class Level { Info, Warning, Error };
  explicit Banner(QWidget* parent = nullptr);
  // Shows `text`, replacing what was shown unless that is more severe (then it
  // goes on a second line); repeated identical notices are counted, not stacked.
  void showNotice(const QString& text, Level level = Level::Error);
  void dismiss();
  QString text() const;
  Level level() const { return level_; }
  bool shown() const { return shown_; }
  // A fixed tool bar of `window` (on its own row) holding a new banner; hidden while the banner is.
  static Banner* addToWindow(QMainWindow* window);

 signals:
  void dismissed();

 private:
  QLabel* label_;
  QToolButton* close_;
  QToolBar* bar_ = nullptr;
  void render();
  QString text_, secondary_;
  Level level_ = Level::Info;
  int repeats_ = 0;
  bool shown_ = false;
};

}  // namespace sightline::gui
