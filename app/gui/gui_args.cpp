#include "gui_args.hpp"

#include <cstdio>
#include <cstdlib>

#include <QCommandLineParser>
#include <QCoreApplication>

#include "sightline/widgets/app_setup.hpp"

namespace sightline::gui {
namespace {

int usageError(const QString& msg) {
  std::fprintf(stderr, "sightline: %s\n(sightline --help lists the options)\n", qPrintable(msg));
  return 2;
}

}  // namespace

bool displayAvailable() {
  for (const char* v : {"DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM"})
    if (const char* s = std::getenv(v); s && *s) return true;
  return false;
}

namespace {
// The options beyond --help and --version.
struct Options {
  const QCommandLineOption scenario{"scenario", "Simulator scenario: built-in name or JSON file.", "NAME|FILE"};
  const QCommandLineOption source{"source", "Frame source instead of the simulator: camera:N, /dev/videoN, a network "
                                            "camera (http://… MJPEG, rtsp://…; reconnected when it drops), a folder "
                                            "of images, a video file, or a recording folder (camera.yaml, images/, "
                                            "poses.csv: played with a timeline).", "SPEC"};
  const QCommandLineOption camera{"camera", "Camera file (ROS camera_info YAML with mount).", "FILE"};
  const QCommandLineOption preset{"preset", "Parameter preset (JSON).", "FILE"};
  const QCommandLineOption floorModel{"floor-model", "Colour floor model to start from (sightline-cli learn-floor).",
                                      "FILE"};
  const QCommandLineOption groundLut{"ground-lut", "Clarke's pixel-to-floor lookup table (sightline-cli calibrate "
                                                  "lut); sets ground.model=lut.", "FILE"};
  const QCommandLineOption set{"set", "Override one parameter (repeatable).", "KEY=VALUE"};
  const QCommandLineOption record{"record", "Record from the start into DIR (images/, camera.yaml, poses.csv, "
                                            "commands.csv, link.jsonl, params.json); Ctrl+R toggles.", "DIR"};
  const QCommandLineOption shot{"screenshot", "Run, save a window screenshot to PATH after the frames given by "
                                              "--screenshot-frames, and quit.", "PATH"};
  const QCommandLineOption shotFrames{"screenshot-frames", "Frames to show before --screenshot (default 40).", "N", "40"};
  const QCommandLineOption shotCmp{"screenshot-comparison", "With --screenshot: also save the method comparison figure "
                                                            "(input, each enabled detector, fused mask) to PATH.", "PATH"};
  const QCommandLineOption shotReport{"screenshot-report", "With --screenshot: also save the report figure (four "
                                                           "panes, parameters; PNG and PDF) to PATH.", "PATH"};
  const QCommandLineOption shotPlots{"screenshot-plots", "With --screenshot: also save the Plots pane to PATH.", "PATH"};
  const QCommandLineOption shotDir{"screenshot-dir", "Folder for F12 / Shift+F12 screenshots.", "DIR"};
  const QCommandLineOption quitAfter{"quit-after-s", "Quit after N seconds.", "N"};
  const QCommandLineOption statsLog{"stats-log", "Append a CSV line every 10 s to FILE (run time, fps, median "
                                                 "pipeline ms, resident MB, collisions, simulated s): for soak runs.",
                                    "FILE"};
  const QCommandLineOption mode{"mode", "Start in drive mode manual|assisted|autonomous.", "MODE", "manual"};
  const QCommandLineOption noSettings{"no-settings", "Neither read nor write the settings file (last source, camera, "
                                                    "preset, layout, link; also SIGHTLINE_NO_SETTINGS=1)."};
  const QCommandLineOption simLink{"sim-link", "How the simulated robot is driven: arcos (the ARCOS client over "
                                               "loopback, default) or direct (in-process).", "arcos|direct", "arcos"};
};
}  // namespace

std::optional<GuiArgs> parseGuiArgs(int argc, char** argv, int& exitCode) {
  // A QCoreApplication needs no display; it goes before the QApplication is made.
  QCoreApplication core(argc, argv);
  QCoreApplication::setApplicationName("sightline");
  QCoreApplication::setApplicationVersion(SIGHTLINE_VERSION);
  QCommandLineParser cli;
  cli.setApplicationDescription("Sightline: monocular-camera obstacle avoidance workbench. "
                                "With no arguments it opens on the built-in simulator.");
  const QCommandLineOption help = cli.addHelpOption();
  const QCommandLineOption version = cli.addVersionOption();
  const Options o;
  cli.addOptions({o.scenario, o.source, o.camera, o.preset, o.floorModel, o.groundLut, o.set, o.record, o.shot,
                  o.shotFrames, o.shotCmp, o.shotReport, o.shotPlots, o.shotDir, o.quitAfter, o.statsLog, o.mode, o.simLink, o.noSettings});
  exitCode = 0;
  if (!cli.parse(QCoreApplication::arguments())) return exitCode = usageError(cli.errorText()), std::nullopt;
  if (cli.isSet(help)) {
    std::fputs(qPrintable(cli.helpText()), stdout);
    return std::nullopt;
  }
  if (cli.isSet(version)) {
    std::printf("sightline %s\n", SIGHTLINE_VERSION);
    return std::nullopt;
  }
  if (!cli.positionalArguments().isEmpty())
    return exitCode = usageError("unexpected argument '" + cli.positionalArguments().first() + "'"), std::nullopt;

  GuiArgs a;
  SessionOptions& opt = a.session;
  opt.scenario = cli.value(o.scenario).toStdString();
  opt.source = cli.value(o.source).toStdString();
  opt.cameraFile = cli.value(o.camera).toStdString();
  opt.preset = cli.value(o.preset).toStdString();
  opt.floorModel = cli.value(o.floorModel).toStdString();
  opt.simLink = cli.value(o.simLink).toStdString();
  for (const QString& s : cli.values(o.set)) opt.assignments.push_back(s.toStdString());
  a.groundLut = cli.value(o.groundLut);
  if (cli.isSet(o.groundLut)) opt.assignments.push_back("ground.model=lut");
  a.sourceGiven = cli.isSet(o.source);
  a.cameraGiven = cli.isSet(o.camera);
  a.presetGiven = cli.isSet(o.preset);
  a.noSettings = cli.isSet(o.noSettings);
  a.recordDir = cli.value(o.record);
  a.screenshot = cli.value(o.shot);
  a.screenshotComparison = cli.value(o.shotCmp);
  a.screenshotReport = cli.value(o.shotReport);
  a.screenshotPlots = cli.value(o.shotPlots);
  a.screenshotDir = cli.value(o.shotDir);
  a.statsLog = cli.value(o.statsLog);
  bool ok = true;
  a.screenshotFrames = cli.value(o.shotFrames).toInt(&ok);
  if (!ok || a.screenshotFrames < 1)
    return exitCode = usageError("--screenshot-frames needs a positive integer"), std::nullopt;
  if (cli.isSet(o.quitAfter)) {
    a.quitAfter_s = cli.value(o.quitAfter).toDouble(&ok);
    if (!ok || a.quitAfter_s <= 0) return exitCode = usageError("--quit-after-s needs a positive number"), std::nullopt;
  }
  for (const QCommandLineOption* extra : {&o.shotCmp, &o.shotReport, &o.shotPlots})
    if (cli.isSet(*extra) && !cli.isSet(o.shot))
      return exitCode = usageError("--" + extra->names().first() + " needs --screenshot"), std::nullopt;
  const auto m = parseDriveMode(cli.value(o.mode));
  if (!m) return exitCode = usageError("--mode must be manual, assisted or autonomous"), std::nullopt;
  a.mode = *m;
  return a;
}

}  // namespace sightline::gui
