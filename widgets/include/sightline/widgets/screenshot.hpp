#pragma once
// PNG export of the whole window or of one pane, named after the time:
// sightline-YYYYmmdd-HHMMSS[-pane].png in a configurable folder.
#include <QDateTime>
#include <QPixmap>
#include <QString>

class QWidget;

namespace sightline::gui {

// "sightline-20240131-142501.png" or "sightline-20240131-142501-camera.png".
QString screenshotFileName(const QDateTime& when, const QString& pane = {});

// The default folder: ~/Pictures if it exists, else the current directory.
QString defaultScreenshotFolder();

// Screenshots and figures are written at twice the logical size: sharp text
// and lines in a report, whatever the screen's own pixel ratio.
constexpr double kScreenshotScale = 2.0;

// Renders `w` with its children (VTK/OpenGL ones included: their framebuffer
// is scaled, the widgets' own painting is redrawn at `scale`) into a pixmap of
// size w->size() * scale with that device pixel ratio.
QPixmap grabWidget(QWidget* w, double scale = kScreenshotScale);

// Grabs `w` at `scale` and writes it to `path` as PNG.
// Returns an error message, or empty on success.
QString saveWidgetPng(QWidget* w, const QString& path, double scale = kScreenshotScale);

}  // namespace sightline::gui
