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

QPixmap grabWidget(QWidget* w, double scale) {
  if (!w || w->size().isEmpty()) return {};
  const double s = scale > 0 ? scale : w->devicePixelRatioF();
  QPixmap px(w->size() * s);
  px.setDevicePixelRatio(s);
  px.fill(Qt::transparent);
  w->render(&px, QPoint(), QRegion(), QWidget::DrawWindowBackground | QWidget::DrawChildren);
  return px;
}

QString saveWidgetPng(QWidget* w, const QString& path, double scale) {
  if (!w) return QStringLiteral("nothing to capture");
  const QFileInfo fi(path);
  if (!fi.absoluteDir().exists()) return QStringLiteral("folder does not exist: %1").arg(fi.absolutePath());
  const QPixmap px = grabWidget(w, scale);
  if (px.isNull()) return QStringLiteral("could not capture the window");
  if (!px.save(path, "PNG")) return QStringLiteral("could not write %1").arg(path);
  return {};
}

}  // namespace sightline::gui
