// sightline: the GUI. Parses arguments, builds a Session and the MainWindow,
// and (for --screenshot) saves a window capture after N frames and quits.
#include <cstdio>

#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>

#include "sightline/widgets/app_setup.hpp"
#include "sightline/widgets/main_window.hpp"
#include "sightline/widgets/session.hpp"

int main(int argc, char** argv) {
  // Must precede QApplication for the VTK view (PLATFORM.md).
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setApplicationName("sightline");
  QApplication::setApplicationVersion(SIGHTLINE_VERSION);
  sightline::gui::setupApplication(app);

  QCommandLineParser cli;
  cli.setApplicationDescription("Sightline: monocular-camera obstacle avoidance workbench. "
                                "With no arguments it opens on the built-in simulator.");
  cli.addHelpOption();
  cli.addVersionOption();
  const QCommandLineOption scenario("scenario", "Simulator scenario: built-in name or JSON file.", "NAME|FILE");
  const QCommandLineOption source("source", "Frame source instead of the simulator: camera:N, /dev/videoN, a folder "
                                            "of images or a video file.", "SPEC");
  const QCommandLineOption camera("camera", "Camera file (ROS camera_info YAML with mount).", "FILE");
  const QCommandLineOption preset("preset", "Parameter preset (JSON).", "FILE");
  const QCommandLineOption floorModel("floor-model", "Colour floor model to start from (sightline-cli learn-floor).",
                                      "FILE");
  const QCommandLineOption set("set", "Override one parameter (repeatable).", "KEY=VALUE");
  const QCommandLineOption shot("screenshot", "Run, save a window screenshot to PATH after the frames given by "
                                              "--screenshot-frames, and quit.", "PATH");
  const QCommandLineOption shotFrames("screenshot-frames", "Frames to show before --screenshot (default 40).", "N", "40");
  const QCommandLineOption shotCmp("screenshot-comparison", "With --screenshot: also save the method comparison figure "
                                                            "(input, each enabled detector, fused mask) to PATH.", "PATH");
  const QCommandLineOption shotDir("screenshot-dir", "Folder for F12 / Shift+F12 screenshots.", "DIR");
  const QCommandLineOption quitAfter("quit-after-s", "Quit after N seconds.", "N");
  const QCommandLineOption mode("mode", "Start in drive mode manual|assisted|autonomous.", "MODE", "manual");
  const QCommandLineOption simLink("sim-link", "How the simulated robot is driven: arcos (the ARCOS client over "
                                               "loopback, default) or direct (in-process).", "arcos|direct", "arcos");
  cli.addOptions({scenario, source, camera, preset, floorModel, set, shot, shotFrames, shotCmp, shotDir, quitAfter, mode, simLink});
  cli.process(app);

  sightline::gui::SessionOptions opt;
  opt.scenario = cli.value(scenario).toStdString();
  opt.source = cli.value(source).toStdString();
  opt.cameraFile = cli.value(camera).toStdString();
  opt.preset = cli.value(preset).toStdString();
  opt.floorModel = cli.value(floorModel).toStdString();
  opt.simLink = cli.value(simLink).toStdString();
  for (const QString& a : cli.values(set)) opt.assignments.push_back(a.toStdString());
  bool ok = true;
  const int frames = cli.value(shotFrames).toInt(&ok);
  if (!ok || frames < 1) return std::fprintf(stderr, "sightline: --screenshot-frames needs a positive integer\n"), 2;
  double quitS = 0;
  if (cli.isSet(quitAfter)) {
    quitS = cli.value(quitAfter).toDouble(&ok);
    if (!ok || quitS <= 0) return std::fprintf(stderr, "sightline: --quit-after-s needs a positive number\n"), 2;
  }
  if (cli.isSet(shotCmp) && !cli.isSet(shot))
    return std::fprintf(stderr, "sightline: --screenshot-comparison needs --screenshot\n"), 2;
  const auto startMode = sightline::gui::parseDriveMode(cli.value(mode));
  if (!startMode) return std::fprintf(stderr, "sightline: --mode must be manual, assisted or autonomous\n"), 2;

  std::string error;
  auto session = sightline::gui::Session::create(opt, error);
  if (!session) return std::fprintf(stderr, "sightline: %s\n", error.c_str()), 2;

  sightline::gui::MainWindow window(*session);
  if (cli.isSet(shotDir)) window.setScreenshotFolder(cli.value(shotDir));
  window.setMode(*startMode);
  window.show();
  session->start();

  int rc = 0;
  if (cli.isSet(shot)) sightline::gui::screenshotAfterFrames(window, cli.value(shot), frames, rc, cli.value(shotCmp));
  if (quitS > 0) QTimer::singleShot(static_cast<int>(quitS * 1000), &app, &QApplication::quit);
  const int appRc = app.exec();
  session->stop();
  return rc ? rc : appRc;
}
