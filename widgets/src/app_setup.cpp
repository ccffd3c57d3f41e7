#include "sightline/widgets/app_setup.hpp"

#include <cstdio>
#include <memory>

#include <QApplication>
#include <QIcon>
#include <QPalette>
#include <QStyleFactory>
#include <QTimer>

#include "sightline/widgets/main_window.hpp"
#include "sightline/widgets/plots_pane.hpp"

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

void screenshotAfterFrames(MainWindow& window, const QString& path, int frames, int& rc, const ExtraShots& extra) {
  auto done = std::make_shared<bool>(false);
  QObject::connect(&window, &MainWindow::resultShown, &window, [&window, path, frames, &rc, done, extra](quint64) {
    if (*done || window.shownCount() < static_cast<std::uint64_t>(frames)) return;
    *done = true;
    // Each figure: its path on stdout, or a message and rc = 1.
    const auto report = [&rc](const QString& file, const QString& what, bool saved) {
      if (saved) {
        std::printf("%s\n", qPrintable(file));
        return;
      }
      std::fprintf(stderr, "sightline: could not save the %s to %s\n", qPrintable(what), qPrintable(file));
      rc = 1;
    };
    report(path, "screenshot", !window.saveWindowScreenshot(path).isEmpty());
    if (!extra.comparison.isEmpty())
      report(extra.comparison, "comparison figure", !window.saveComparisonFigure(extra.comparison).isEmpty());
    if (!extra.report.isEmpty())
      report(extra.report, "report figure", !window.saveReportFigure(extra.report).isEmpty());
    if (!extra.plots.isEmpty())
      report(extra.plots, "plots pane", window.plotsPane() && window.plotsPane()->savePng(extra.plots).isEmpty());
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
