#pragma once
// The `sightline` command line, parsed before any QApplication exists so that
// --help, --version and argument mistakes work without a display.
#include <optional>

#include <QString>

#include "sightline/widgets/session.hpp"

namespace sightline::gui {

struct GuiArgs {
  SessionOptions session;
  QString screenshot, screenshotComparison, screenshotReport, screenshotPlots, screenshotDir, recordDir;
  QString groundLut;  // --ground-lut FILE: Clarke's lookup table (main.cpp loads it)
  QString statsLog;   // --stats-log FILE: a CSV line every 10 s (stats_log.hpp)
  int screenshotFrames = 40;
  double quitAfter_s = 0;
  DriveMode mode = DriveMode::Manual;
  // The settings file (session_host.hpp): which options the command line gave, and --no-settings.
  bool sourceGiven = false, cameraGiven = false, presetGiven = false, noSettings = false;
};

// The arguments, or the exit code (0 after --help / --version, 2 after a
// mistake, with the message on stderr).
std::optional<GuiArgs> parseGuiArgs(int argc, char** argv, int& exitCode);

// Whether a window can be shown at all (X11, Wayland or a Qt platform chosen).
bool displayAvailable();

}  // namespace sightline::gui
