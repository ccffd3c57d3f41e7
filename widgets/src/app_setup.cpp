#include "sightline/widgets/app_setup.hpp"

#include <cstdio>
#include <memory>

#include <QApplication>
#include <QIcon>
#include <QPalette>
#include <QStyleFactory>
#include <QTimer>

#include "sightline/widgets/main_window.hpp"

static void initSightlineResources() { Q_INIT_RESOURCE(sightline); }

namespace sightline::gui {

void setupApplication(QApplication& app) {
  initSightlineResources();
  app.setStyle(QStyleFactory::create("Fusion"));
  QPalette p;
  p.setColor(QPalette::Window, QColor(38, 41, 47));
  p.setColor(QPalette::WindowText, QColor(225, 228, 232));
  p.setColor(QPalette::Base, QColor(28, 30, 35));
  p.setColor(QPalette::AlternateBase, QColor(44, 48, 56));
  p.setColor(QPalette::Text, QColor(225, 228, 232));
  p.setColor(QPalette::Button, QColor(52, 56, 64));
  p.setColor(QPalette::ButtonText, QColor(225, 228, 232));
  p.setColor(QPalette::Highlight, QColor(64, 128, 220));
  p.setColor(QPalette::HighlightedText, Qt::white);
  p.setColor(QPalette::ToolTipBase, QColor(250, 250, 235));
  p.setColor(QPalette::ToolTipText, Qt::black);
  p.setColor(QPalette::Disabled, QPalette::Text, QColor(120, 124, 130));
  p.setColor(QPalette::Disabled, QPalette::ButtonText, QColor(120, 124, 130));
  p.setColor(QPalette::Disabled, QPalette::WindowText, QColor(120, 124, 130));
  app.setPalette(p);
  app.setWindowIcon(QIcon(":/sightline/icons/sightline.png"));
}

std::optional<DriveMode> parseDriveMode(const QString& text) {
  const QString t = text.trimmed().toLower();
  if (t == "manual") return DriveMode::Manual;
  if (t == "assisted") return DriveMode::Assisted;
  if (t == "autonomous" || t == "auto") return DriveMode::Autonomous;
  return std::nullopt;
}

void screenshotAfterFrames(MainWindow& window, const QString& path, int frames, int& rc,
                           const QString& comparisonPath) {
  auto done = std::make_shared<bool>(false);
  QObject::connect(&window, &MainWindow::resultShown, &window, [&window, path, frames, &rc, done, comparisonPath](quint64) {
    if (*done || window.shownCount() < static_cast<std::uint64_t>(frames)) return;
    *done = true;
    if (window.saveWindowScreenshot(path).isEmpty()) {
      std::fprintf(stderr, "sightline: could not save the screenshot to %s\n", qPrintable(path));
      rc = 1;
    } else {
      std::printf("%s\n", qPrintable(path));
    }
    if (!comparisonPath.isEmpty()) {
      if (window.saveComparisonFigure(comparisonPath).isEmpty()) {
        std::fprintf(stderr, "sightline: could not save the comparison figure to %s\n", qPrintable(comparisonPath));
        rc = 1;
      } else {
        std::printf("%s\n", qPrintable(comparisonPath));
      }
    }
    QTimer::singleShot(0, qApp, &QApplication::quit);
  });
  QTimer::singleShot(60000, &window, [done, &rc] {
    if (*done) return;
    *done = true;
    std::fprintf(stderr, "sightline: no frames within 60 s, no screenshot\n");
    rc = 1;
    QApplication::quit();
  });
}

}  // namespace sightline::gui
