// sightline: the GUI. Parses arguments (before any display is needed), builds
// a Session and the MainWindow, and (for --screenshot) saves a window capture
// after N frames and quits.
#include <cstdio>
#include <cstdlib>

#include <QApplication>
#include <QGuiApplication>
#include <QMessageBox>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <opencv2/core/utility.hpp>

#include "gui_args.hpp"
#include "stats_log.hpp"
#include "sightline/geometry/ground_lut.hpp"
#include "sightline/geometry/ground_model.hpp"
#include "sightline/widgets/app_setup.hpp"
#include "sightline/widgets/main_window.hpp"
#include "sightline/widgets/record_action.hpp"
#include "sightline/widgets/session.hpp"
#include "sightline/widgets/session_host.hpp"

namespace {

// On stderr always; in a dialog too when a person may be looking (a desktop
// launch shows no terminal). SIGHTLINE_NO_DIALOGS=1 or an offscreen platform: stderr only.
int startupError(const QString& msg) {
  std::fprintf(stderr, "sightline: %s\n", qPrintable(msg));
  const QString platform = QGuiApplication::platformName();
  const char* noDialogs = std::getenv("SIGHTLINE_NO_DIALOGS");
  if (platform != "offscreen" && platform != "minimal" && !(noDialogs && *noDialogs && *noDialogs != '0'))
    QMessageBox::critical(nullptr, QObject::tr("Sightline cannot start"), msg);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int rc = 0;
  const auto args = sightline::gui::parseGuiArgs(argc, argv, rc);
  if (!args) return rc;
  if (!sightline::gui::displayAvailable())
    return std::fprintf(stderr, "sightline: no display (DISPLAY and WAYLAND_DISPLAY are not set); the window needs "
                                "one. sightline-cli runs headless.\n"), 2;

  // Must precede QApplication for the VTK view (PLATFORM.md).
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setApplicationName("sightline");
  QApplication::setApplicationVersion(SIGHTLINE_VERSION);
  sightline::gui::setupApplication(app);
  // One OpenCV thread, as `process` and `run` default to: the pipeline worker,
  // the simulator's renderer and the painting already share the cores, and
  // OpenCV's pool splitting each blur and Canny across them made every frame
  // wait for a worker the renderer held (status-bar total up by half, fewer fps).
  cv::setNumThreads(1);

  std::string error;
  if (!args->groundLut.isEmpty()) {  // before the session builds its ground model from it
    auto lut = sightline::readGroundLut(args->groundLut.toStdString(), error);
    if (!lut) return startupError("--ground-lut: " + QString::fromStdString(error));
    sightline::setGroundLut(std::make_shared<sightline::GroundLut>(std::move(*lut)));
  }
  sightline::gui::HostOptions hopt;
  hopt.session = args->session;
  hopt.sourceGiven = args->sourceGiven;
  hopt.cameraGiven = args->cameraGiven;
  hopt.presetGiven = args->presetGiven;
  if (!args->noSettings && !sightline::gui::AppSettings::disabledByEnvironment())
    hopt.settingsPath = sightline::gui::AppSettings::defaultPath();
  sightline::gui::SessionHost host(hopt);
  if (const QString err = host.start(); !err.isEmpty()) return startupError(err);
  sightline::gui::Session* session = host.session();
  if (const auto lut = sightline::groundLut(); lut && !args->groundLut.isEmpty() &&
      (lut->imageWidth != session->camera().width || lut->imageHeight != session->camera().height))
    return startupError(QString("--ground-lut: '%1' is for %2x%3 images but the camera is %4x%5 (make it with "
                                "`sightline-cli calibrate lut --camera` for this camera)")
                            .arg(args->groundLut).arg(lut->imageWidth).arg(lut->imageHeight)
                            .arg(session->camera().width).arg(session->camera().height));

  sightline::gui::MainWindow& window = *host.window();
  if (!args->screenshotDir.isEmpty()) window.setScreenshotFolder(args->screenshotDir);
  window.setMode(args->mode);
  if (!args->recordDir.isEmpty() && !window.recordAction()->startInto(args->recordDir))
    return startupError(window.recordAction()->lastError());

  if (!args->screenshot.isEmpty())
    sightline::gui::screenshotAfterFrames(window, args->screenshot, args->screenshotFrames, rc,
                                          {args->screenshotComparison, args->screenshotReport, args->screenshotPlots});
  sightline::gui::StatsLog stats;
  if (!args->statsLog.isEmpty())
    if (const QString err = stats.open(args->statsLog, *session); !err.isEmpty()) return startupError(err);
  // File → Open recording… replaces the session and the window.
  QObject::connect(&host, &sightline::gui::SessionHost::windowReplaced, &app, [&](sightline::gui::MainWindow*) {
    stats.follow(*host.session());
  });
  if (args->quitAfter_s > 0) QTimer::singleShot(static_cast<int>(args->quitAfter_s * 1000), &app, &QApplication::quit);
  const int appRc = app.exec();
  host.window()->recordAction()->stop();  // the recording's last rows and recording.json
  host.session()->stop();
  if (const QString err = host.saveSettings(); !err.isEmpty())
    std::fprintf(stderr, "sightline: settings not saved: %s\n", qPrintable(err));
  return rc ? rc : appRc;
}
