#pragma once
// The settings file (issue 11, start-up): what the GUI remembers between runs —
// the last source, camera file, preset, window layout (geometry and dock
// state) and robot link — as JSON in the XDG config folder
// ($XDG_CONFIG_HOME/sightline/settings.json). Command-line options override it.
// A corrupt or unreadable file never stops the program: load() gives the
// defaults and a one-line warning for the window.
#include <QByteArray>
#include <QString>

#include "sightline/widgets/connection_panel.hpp"

namespace sightline::gui {

struct StoredSettings {
  QString source;      // "" = the simulator
  QString camera;      // camera file of that source ("" = the source's own or a default)
  QString preset;      // the last preset file loaded or saved
  QByteArray geometry;     // QMainWindow::saveGeometry()
  QByteArray windowState;  // QMainWindow::saveState(): docks and tool bars
  bool hasLink = false;
  ConnectionRequest link;  // the last robot connection asked for (shown in the panel, not connected)
  bool operator==(const StoredSettings&) const = default;
};

class AppSettings {
 public:
  // $XDG_CONFIG_HOME/sightline/settings.json (QStandardPaths::AppConfigLocation).
  static QString defaultPath();
  // SIGHTLINE_NO_SETTINGS=1 in the environment: neither read nor written.
  static bool disabledByEnvironment();
  explicit AppSettings(QString path) : path_(std::move(path)) {}
  QString path() const { return path_; }
  // The stored values, or the defaults with `warning` set ("" when all was well;
  // a missing file is no warning).
  StoredSettings load(QString& warning) const;
  // Writes atomically; "" or why not.
  QString save(const StoredSettings& s) const;

 private:
  QString path_;
};

}  // namespace sightline::gui
