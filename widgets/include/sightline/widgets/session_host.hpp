#pragma once
// Owns the running Session and its MainWindow, so that File → Open recording…
// can replace the source in a running program: a new Session is built first
// (a bad folder leaves the old one running and says why in the window), then
// a new window takes the old one's place, layout, drive mode and sliders.
// Also the settings file (app_settings.hpp): read before the session is
// built (command-line options win), written when the window closes.
#include <memory>

#include <QObject>
#include <QStringList>

#include "sightline/widgets/app_settings.hpp"
#include "sightline/widgets/session.hpp"

namespace sightline::gui {

class MainWindow;

struct HostOptions {
  SessionOptions session;
  // Which of the session's options the command line gave (those win over the settings file).
  bool sourceGiven = false, cameraGiven = false, presetGiven = false;
  QString settingsPath;  // "" = no settings file (--no-settings, SIGHTLINE_NO_SETTINGS=1)
};

class SessionHost : public QObject {
  Q_OBJECT
 public:
  explicit SessionHost(HostOptions opt, QObject* parent = nullptr);
  ~SessionHost() override;  // the window goes before the session it shows

  // Reads the settings, builds the session and the window, shows it, starts
  // the session. "" or the start-up error (nothing shown then).
  QString start();
  Session* session() const { return session_.get(); }
  MainWindow* window() const { return window_.get(); }
  // Notices of the start (a corrupt settings file, a remembered source that is gone).
  const QStringList& notices() const { return notices_; }

  // Replaces the source with `spec` (a recording folder, as --source DIR).
  // "" on success; else the reason, shown in the window, and the old source runs on.
  QString openSource(const QString& spec);

  // What the settings file would hold now; and writing it ("" or why not).
  StoredSettings currentSettings() const;
  QString saveSettings() const;

 signals:
  void windowReplaced(sightline::gui::MainWindow* window);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  std::unique_ptr<Session> createSession(QString& error);
  void adoptWindow(std::unique_ptr<MainWindow> w);
  HostOptions opt_;
  StoredSettings stored_;
  QString preset_;  // the preset file last given, loaded or saved
  QStringList notices_;
  std::unique_ptr<Session> session_;
  std::unique_ptr<MainWindow> window_;
};

}  // namespace sightline::gui
