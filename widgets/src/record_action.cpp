#include "sightline/widgets/record_action.hpp"

#include <QDateTime>
#include <QDir>
#include <QFileInfo>
#include <QStandardPaths>
#include <QTimer>

#include "sightline/widgets/session.hpp"

namespace sightline::gui {
namespace {
const char* const kIdleText = "● Record (Ctrl+R)";
}

RecordAction::RecordAction(Session& session, QObject* parent) : QAction(parent), session_(session) {
  setObjectName("recordAction");
  setText(tr(kIdleText));
  setCheckable(true);
  setShortcut(QKeySequence(QStringLiteral("Ctrl+R")));
  setToolTip(tr("Record the frames, poses, commands, link and parameter changes into a folder that "
                "`--source DIR` replays and `sightline-cli process` reads (Ctrl+R toggles)"));
  QString videos = QStandardPaths::writableLocation(QStandardPaths::MoviesLocation);
  if (videos.isEmpty()) videos = QDir::homePath();
  base_ = QDir(videos).filePath("sightline");
  timer_ = new QTimer(this);
  timer_->setInterval(500);
  connect(timer_, &QTimer::timeout, this, &RecordAction::refresh);
  connect(this, &QAction::triggered, this, &RecordAction::onToggled);
}

bool RecordAction::recording() const { return session_.live().recordingStats().has_value(); }

QString RecordAction::nextFolder() const {
  if (!named_.isEmpty()) {
    for (int n = namedCount_ + 1;; ++n) {
      const QString d = named_ + "-" + QString::number(n);
      if (!QFileInfo::exists(QDir(d).filePath("poses.csv"))) return d;
    }
  }
  return QDir(base_).filePath("recording-" + QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss"));
}

bool RecordAction::startInto(const QString& dir) {
  const std::string err = session_.live().startRecording(dir.toStdString());
  if (!err.empty()) {
    lastError_ = QString::fromStdString(err);
    setChecked(false);
    emit message(tr("recording not started: %1").arg(lastError_), true);
    return false;
  }
  if (named_.isEmpty()) named_ = dir;  // the first folder names the later ones
  else ++namedCount_;
  folder_ = dir;
  lastError_.clear();
  setChecked(true);
  timer_->start();
  refresh();
  emit message(tr("recording into %1").arg(dir), false);
  emit recordingChanged(true);
  return true;
}

void RecordAction::stop() {
  const auto st = session_.live().stopRecording();
  timer_->stop();
  setChecked(false);
  setText(tr(kIdleText));
  if (!st) return;
  QString text = tr("recorded %1 frames in %2 s into %3").arg(st->framesWritten).arg(st->duration_s, 0, 'f', 1).arg(folder_);
  if (st->framesDropped > 0) text += tr(" (%1 frames dropped: the disk could not keep up)").arg(st->framesDropped);
  if (!st->error.empty()) text += tr(" — error: %1").arg(QString::fromStdString(st->error));
  emit message(text, !st->error.empty());
  emit recordingChanged(false);
}

void RecordAction::onToggled(bool on) {
  if (on && !recording()) startInto(nextFolder());
  else if (!on) stop();
}

void RecordAction::refresh() {
  const auto st = session_.live().recordingStats();
  if (!st) return;
  if (!st->error.empty()) {  // the disk failed: stop and say so rather than record nothing
    stop();
    return;
  }
  setText(tr("■ Stop recording  %1 s · %2 frames").arg(st->duration_s, 0, 'f', 0).arg(st->framesWritten));
}

}  // namespace sightline::gui
