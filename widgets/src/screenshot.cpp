#include "sightline/widgets/screenshot.hpp"

#include <QDir>
#include <QFileInfo>
#include <QPixmap>
#include <QStandardPaths>
#include <QWidget>

namespace sightline::gui {

QString screenshotFileName(const QDateTime& when, const QString& pane) {
  QString name = QStringLiteral("sightline-") + when.toString("yyyyMMdd-HHmmss");
  if (!pane.isEmpty()) name += "-" + pane;
  return name + ".png";
}

QString defaultScreenshotFolder() {
  const QString pics = QStandardPaths::writableLocation(QStandardPaths::PicturesLocation);
  if (!pics.isEmpty() && QFileInfo(pics).isDir()) return pics;
  return QDir::currentPath();
}

QString saveWidgetPng(QWidget* w, const QString& path) {
  if (!w) return QStringLiteral("nothing to capture");
  const QFileInfo fi(path);
  if (!fi.absoluteDir().exists()) return QStringLiteral("folder does not exist: %1").arg(fi.absolutePath());
  const QPixmap px = w->grab();
  if (px.isNull()) return QStringLiteral("could not capture the window");
  if (!px.save(path, "PNG")) return QStringLiteral("could not write %1").arg(path);
  return {};
}

}  // namespace sightline::gui
