#include "sightline/widgets/session_host.hpp"

#include <cstdio>

#include <QCloseEvent>
#include <QDir>
#include <QFileInfo>

#include "sightline/pipeline/frame_source.hpp"
#include "sightline/session/replay_source.hpp"
#include "sightline/widgets/banner.hpp"
#include "sightline/widgets/connection_panel.hpp"
#include "sightline/widgets/main_window.hpp"
#include "sightline/widgets/param_panel.hpp"
#include "sightline/widgets/record_action.hpp"
#include "sightline/widgets/status_panel.hpp"

namespace sightline::gui {
namespace {

// Paths are remembered absolute (the next start may be in another folder); other specs as given.
QString absoluteIfPath(const std::string& spec) {
  const QString s = QString::fromStdString(spec);
  if (s.isEmpty() || s.contains(':')) return s;
  const QFileInfo fi(s);
  return fi.exists() ? fi.absoluteFilePath() : s;
}

}  // namespace

SessionHost::SessionHost(HostOptions opt, QObject* parent) : QObject(parent), opt_(std::move(opt)) {}

SessionHost::~SessionHost() {
  if (session_) session_->stop();
  window_.reset();
  session_.reset();
}

QString SessionHost::start() {
  if (!opt_.settingsPath.isEmpty()) {
    QString warning;
    stored_ = AppSettings(opt_.settingsPath).load(warning);
    if (!warning.isEmpty()) notices_ << warning;
  }
  if (!opt_.sourceGiven && !stored_.source.isEmpty()) {
    opt_.session.source = stored_.source.toStdString();
    if (!opt_.cameraGiven) opt_.session.cameraFile = stored_.camera.toStdString();
  }
  if (!opt_.presetGiven && !stored_.preset.isEmpty()) opt_.session.preset = stored_.preset.toStdString();
  QString error;
  auto s = createSession(error);
  if (!s) return error;
  preset_ = absoluteIfPath(opt_.session.preset);
  session_ = std::move(s);
  auto w = std::make_unique<MainWindow>(*session_);
  if (!stored_.geometry.isEmpty()) w->restoreGeometry(stored_.geometry);
  if (!stored_.windowState.isEmpty()) w->restoreState(stored_.windowState);
  if (stored_.hasLink) w->connectionPanel()->setRequest(stored_.link);
  for (const QString& n : notices_) w->banner()->showNotice(n, Banner::Level::Warning);
  adoptWindow(std::move(w));
  session_->start();
  return {};
}

// The session of the options; a remembered source or preset that no longer
// opens is dropped with a notice (the command line's own mistakes are errors).
std::unique_ptr<Session> SessionHost::createSession(QString& error) {
  std::string err;
  if (auto s = Session::create(opt_.session, err)) return s;
  const QString why = QString::fromStdString(err);
  if (!opt_.sourceGiven && !stored_.source.isEmpty() && opt_.session.source == stored_.source.toStdString()) {
    notices_ << tr("the last source '%1' does not open (%2): the simulator instead").arg(stored_.source, why);
    opt_.session.source.clear();
    if (!opt_.cameraGiven) opt_.session.cameraFile.clear();
    return createSession(error);
  }
  if (!opt_.presetGiven && !stored_.preset.isEmpty() && opt_.session.preset == stored_.preset.toStdString()) {
    notices_ << tr("the last preset '%1' does not load (%2): defaults instead").arg(stored_.preset, why);
    opt_.session.preset.clear();
    return createSession(error);
  }
  error = why;
  return nullptr;
}

void SessionHost::adoptWindow(std::unique_ptr<MainWindow> w) {
  window_ = std::move(w);
  window_->installEventFilter(this);
  // Queued: the window that asks is replaced, which must not happen inside its own signal.
  connect(window_.get(), &MainWindow::openRecordingRequested, this, [this](const QString& dir) { openSource(dir); },
          Qt::QueuedConnection);
  connect(window_->paramPanel(), &ParamPanel::presetFileChanged, this,
          [this](const QString& path) { preset_ = QFileInfo(path).absoluteFilePath(); });
  window_->show();
}

QString SessionHost::openSource(const QString& spec) {
  QString msg;
  const std::string dir = spec.toStdString();
  if (!QFileInfo(spec).isDir()) msg = tr("'%1' is not a folder").arg(spec);
  else if (!session::isRecordingFolder(dir) && listImageFiles(dir).empty())
    msg = tr("'%1' is not a recording (camera.yaml, images/, poses.csv, as --record writes) nor a folder of images")
              .arg(spec);
  SessionOptions o = opt_.session;
  o.source = dir;
  o.cameraFile.clear();  // a recording brings its camera.yaml
  o.recordDir.clear();
  o.preset.clear();      // the sliders are carried over instead
  std::unique_ptr<Session> next;
  if (msg.isEmpty()) {
    std::string err;
    next = Session::create(o, err);
    if (!next) msg = QString::fromStdString(err);
  }
  if (!next) {
    msg = tr("recording not opened, the current source goes on: %1").arg(msg);
    window_->banner()->showNotice(msg, Banner::Level::Error);
    window_->statusPanel()->showMessage(msg, 0);
    return msg;
  }
  // The new window takes over the old one's place, layout, sliders, drive mode and link fields.
  const ParamValues params = window_->paramPanel()->values();
  const DriveMode mode = session_->control().mode();
  const QByteArray geometry = window_->saveGeometry(), state = window_->saveState();
  const QString shots = window_->screenshotFolder();
  const ConnectionRequest link = window_->connectionPanel()->request();
  window_->recordAction()->stop();
  window_->removeEventFilter(this);
  session_->stop();
  window_.reset();
  session_ = std::move(next);
  opt_.session = o;
  opt_.sourceGiven = true;
  auto w = std::make_unique<MainWindow>(*session_);
  w->restoreGeometry(geometry);
  w->restoreState(state);
  w->setScreenshotFolder(shots);
  w->connectionPanel()->setRequest(link);
  w->paramPanel()->setValues(params);
  session_->live().setParams(params);
  w->setMode(mode);
  adoptWindow(std::move(w));
  session_->start();
  window_->statusPanel()->showMessage(tr("playing %1").arg(spec), 10000);
  emit windowReplaced(window_.get());
  return {};
}

StoredSettings SessionHost::currentSettings() const {
  StoredSettings s;
  s.source = absoluteIfPath(opt_.session.source);
  s.camera = absoluteIfPath(opt_.session.cameraFile);
  s.preset = preset_;
  if (window_) {
    s.geometry = window_->saveGeometry();
    s.windowState = window_->saveState();
    s.hasLink = true;
    s.link = window_->connectionPanel()->request();
  }
  return s;
}

QString SessionHost::saveSettings() const {
  if (opt_.settingsPath.isEmpty()) return {};
  return AppSettings(opt_.settingsPath).save(currentSettings());
}

bool SessionHost::eventFilter(QObject* watched, QEvent* event) {
  if (watched == window_.get() && event->type() == QEvent::Close) {
    if (const QString err = saveSettings(); !err.isEmpty()) std::fprintf(stderr, "sightline: settings not saved: %s\n", qPrintable(err));
  }
  return QObject::eventFilter(watched, event);
}

}  // namespace sightline::gui
