#pragma once
// Small helpers for the `sightline` main (kept here so the main stays thin and
// the behaviour is testable).
#include <optional>

#include <QString>

#include "sightline/control/arbiter.hpp"

class QApplication;

namespace sightline::gui {

class MainWindow;

// Style, palette and icon of the application.
void setupApplication(QApplication& app);

// "manual" | "assisted" | "autonomous" (case-insensitive).
std::optional<DriveMode> parseDriveMode(const QString& text);

// After `frames` results were shown, save a window screenshot to `path` and quit
// the application (and the extra figures of that frame that are asked for); `rc` becomes non-zero if saving failed or no frame
// came within 60 s.
// Figures saved beside the window screenshot, from the same frame (empty = not wanted).
struct ExtraShots {
  QString comparison;  // the method comparison figure
  QString report;      // the report figure (PNG; its PDF beside it)
  QString plots;       // the Plots pane
};
void screenshotAfterFrames(MainWindow& window, const QString& path, int frames, int& rc, const ExtraShots& extra = {});

}  // namespace sightline::gui
