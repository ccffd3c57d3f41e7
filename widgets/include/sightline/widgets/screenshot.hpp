#pragma once
// PNG export of the whole window or of one pane, named after the time:
// sightline-YYYYmmdd-HHMMSS[-pane].png in a configurable folder.
#include <QDateTime>
#include <QString>

class QWidget;

namespace sightline::gui {

// "sightline-20240131-142501.png" or "sightline-20240131-142501-camera.png".
QString screenshotFileName(const QDateTime& when, const QString& pane = {});

// The default folder: ~/Pictures if it exists, else the current directory.
QString defaultScreenshotFolder();

// Grabs `w` (VTK/OpenGL children included) and writes it to `path` as PNG.
// Returns an error message, or empty on success.
QString saveWidgetPng(QWidget* w, const QString& path);

}  // namespace sightline::gui
