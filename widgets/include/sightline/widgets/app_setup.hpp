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
// the application (and, if `comparisonPath` is not empty, the method comparison
// figure of that frame there); `rc` becomes non-zero if saving failed or no frame
// came within 60 s.
void screenshotAfterFrames(MainWindow& window, const QString& path, int frames, int& rc,
                           const QString& comparisonPath = {});

}  // namespace sightline::gui
