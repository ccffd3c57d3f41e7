#pragma once
// The toolbar's record toggle (Ctrl+R): starts the session's Recorder into a
// new folder, shows the elapsed time and frame count while recording, and
// reports what was written when stopped.
#include <QAction>

class QTimer;

namespace sightline::gui {

class Session;

class RecordAction : public QAction {
  Q_OBJECT
 public:
  explicit RecordAction(Session& session, QObject* parent = nullptr);
  // Records into `dir` (created). False when that fails; lastError() says why.
  // Later toggles record into DIR-2, DIR-3 … beside it.
  bool startInto(const QString& dir);
  void stop();  // no-op when not recording
  bool recording() const;
  QString lastError() const { return lastError_; }
  QString folder() const { return folder_; }  // the current or last recording
  // Where toggled recordings go when no --record DIR was given (default: the Videos folder / sightline).
  void setBaseFolder(const QString& dir) { base_ = dir; }
  QString nextFolder() const;

 signals:
  void message(const QString& text, bool isError);
  void recordingChanged(bool on);

 private:
  void onToggled(bool on);
  void refresh();
  Session& session_;
  QTimer* timer_;
  QString base_, named_, folder_, lastError_;
  int namedCount_ = 0;
};

}  // namespace sightline::gui
