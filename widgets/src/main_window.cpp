#include "sightline/widgets/main_window.hpp"

#include <QAction>
#include <QActionGroup>
#include <QApplication>
#include <QContextMenuEvent>
#include <QCursor>
#include <QDateTime>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenu>
#include <QMenuBar>
#include <QSplitter>
#include <QStatusBar>
#include <QTabWidget>
#include <QTimer>
#include <QToolBar>
#include <QVTKOpenGLNativeWidget.h>

#include "sightline/robot/serial_transport.hpp"
#include "sightline/widgets/ab_view.hpp"
#include "sightline/widgets/banner.hpp"
#include "sightline/widgets/calibration_wizard.hpp"
#include "sightline/widgets/camera_controls_panel.hpp"
#include "sightline/widgets/camera_pane.hpp"
#include "sightline/widgets/comparison_figure.hpp"
#include "sightline/widgets/comparison_pane.hpp"
#include "sightline/widgets/connection_panel.hpp"
#include "sightline/widgets/force_pane.hpp"
#include "sightline/widgets/gamepad_panel.hpp"
#include "sightline/widgets/occupancy_view.hpp"
#include "sightline/widgets/param_panel.hpp"
#include "sightline/widgets/record_action.hpp"
#include "sightline/widgets/plots_pane.hpp"
#include "sightline/widgets/report_figure.hpp"
#include "sightline/widgets/result_receiver.hpp"
#include "sightline/widgets/screenshot.hpp"
#include "sightline/widgets/segmentation_pane.hpp"
#include "sightline/widgets/session.hpp"
#include "sightline/widgets/status_panel.hpp"
#include "sightline/widgets/teleop_keys.hpp"
#include "sightline/widgets/timeline.hpp"
#include "sightline/widgets/video_export.hpp"

namespace sightline::gui {

MainWindow::MainWindow(Session& session, QWidget* parent)
    : QMainWindow(parent), session_(session), shotDir_(defaultScreenshotFolder()) {
  setWindowTitle(tr("Sightline — %1").arg(QString::fromStdString(session.sourceDescription())));
  setObjectName("mainWindow");

  buildPanes();
  buildDocks();
  status_ = new StatusPanel(statusBar());
  video_ = new VideoExport(this);
  teleop_ = new TeleopKeys(this);
  qApp->installEventFilter(teleop_);
  buildFileMenu();
  buildToolbar();
  buildRecordReplay();

  buildPaneMenus();
  connectSignals();
  statusTimer_ = new QTimer(this);
  statusTimer_->setInterval(100);
  connect(statusTimer_, &QTimer::timeout, this, &MainWindow::refreshStatus);
  statusTimer_->start();
  setMode(session.control().mode());
  refreshStatus();
  resize(1560, 940);
  camera_->setFocus();
}

void MainWindow::buildPanes() {
  camera_ = new CameraPane;
  seg_ = new SegmentationPane;
  comparison_ = new ComparisonPane;
  force_ = new ForcePane;
  occupancy_ = new OccupancyView;
  camera_->setCamera(session_.camera());
  force_->setCamera(session_.camera());
  occupancy_->setRobotRadius(session_.robotRadius_m());

  auto* top = new QSplitter(Qt::Horizontal);
  top->addWidget(camera_);
  segTabs_ = new QTabWidget;
  segTabs_->setObjectName("segmentationTabs");
  segTabs_->setDocumentMode(true);
  segTabs_->setFocusPolicy(Qt::NoFocus);
  segTabs_->addTab(seg_, tr("Segmentation"));
  segTabs_->addTab(comparison_, tr("Comparison"));
  segTabs_->setTabToolTip(1, tr("All enabled detectors on the current frame side by side (Ctrl+F12 exports it)"));
  ab_ = new AbView(session_.camera(), session_.initialParams());
  segTabs_->addTab(ab_, tr("A/B"));
  segTabs_->setTabToolTip(2, tr("The current sliders (A) against a second preset (B) on the same frames"));
  top->addWidget(segTabs_);
  auto* bottom = new QSplitter(Qt::Horizontal);
  bottom->addWidget(force_);
  bottom->addWidget(occupancy_);
  auto* rows = new QSplitter(Qt::Vertical);
  rows->addWidget(top);
  rows->addWidget(bottom);
  for (auto* sp : {top, bottom, rows}) sp->setChildrenCollapsible(false);
  setCentralWidget(rows);
}

void MainWindow::buildDocks() {
  params_ = new ParamPanel(session_.paramTable(), session_.initialParams());
  auto* pdock = new QDockWidget(tr("Parameters"), this);
  pdock->setObjectName("parametersDock");
  pdock->setWidget(params_);
  pdock->setMinimumWidth(330);
  addDockWidget(Qt::RightDockWidgetArea, pdock);
  connection_ = new ConnectionPanel;
  auto* cdock = new QDockWidget(tr("Robot connection"), this);
  cdock->setObjectName("connectionDock");
  cdock->setWidget(connection_);
  addDockWidget(Qt::RightDockWidgetArea, cdock);
  tabifyDockWidget(pdock, cdock);
  gamepad_ = new GamepadPanel;  // SDL2 pad + on-screen joystick, commands routed like the keys'
  auto* gdock = new QDockWidget(tr("Gamepad"), this);
  gdock->setObjectName("gamepadDock");
  gdock->setWidget(gamepad_);
  tabifyDockWidget(cdock, gdock);
  plots_ = new PlotsPane;  // the last 60 s: stages, fps, nearest range, v/ω, battery, link age
  auto* plotDock = new QDockWidget(tr("Plots"), this);
  plotDock->setObjectName("plotsDock");
  plotDock->setWidget(plots_);
  tabifyDockWidget(gdock, plotDock);
  cameraControls_ = new CameraControlsPanel;  // a local camera's exposure, white balance, gain, size, rate
  const std::string src = session_.sourceDescription();
  cameraControls_->setControls(src.rfind("camera ", 0) == 0 ? activeCameraControls() : nullptr,
                               QString::fromStdString(src));
  auto* camDock = new QDockWidget(tr("Camera"), this);
  camDock->setObjectName("cameraControlsDock");
  camDock->setWidget(cameraControls_);
  tabifyDockWidget(plotDock, camDock);
  pdock->raise();
}

void MainWindow::buildPaneMenus() {
  // Pane context menus: save one pane as PNG.
  for (QWidget* p : panes()) {
    p->setContextMenuPolicy(Qt::CustomContextMenu);
    connect(p, &QWidget::customContextMenuRequested, this, [this, p](const QPoint& at) {
      QMenu menu;
      menu.addAction(tr("Save %1 pane as PNG").arg(paneName(p)), this, [this, p] { savePaneScreenshot(p); });
      menu.addAction(video_->recording() ? tr("Stop the video") : tr("Record %1 pane as MP4").arg(paneName(p)), this,
                     [this, p] { toggleVideo(p); });
      menu.exec(p->mapToGlobal(at));
    });
  }
  occupancy_->vtkWidget()->setContextMenuPolicy(Qt::CustomContextMenu);
  connect(occupancy_->vtkWidget(), &QWidget::customContextMenuRequested, this, [this](const QPoint& at) {
    QMenu menu;
    menu.addAction(tr("Save occupancy pane as PNG"), this, [this] { savePaneScreenshot(occupancy_); });
    menu.exec(occupancy_->vtkWidget()->mapToGlobal(at));
  });
}

void MainWindow::connectSignals() {
  connect(&session_.receiver(), &ResultReceiver::resultReady, this, &MainWindow::showResult);
  connect(&session_.receiver(), &ResultReceiver::resultReady, plots_, &PlotsPane::addResult);
  connect(&session_.receiver(), &ResultReceiver::resultReady, ab_, &AbView::showResult);
  connect(ab_, &AbView::message, status_, [this](const QString& m) { status_->showMessage(m); });
  connect(cameraControls_, &CameraControlsPanel::message, status_, [this](const QString& m) { status_->showMessage(m); });
  plots_->attach(session_);
  connect(video_, &VideoExport::failed, this, [this](const QString& m) {
    videoAction_->setChecked(false);
    status_->showMessage(m, 0);
  });
  connect(plots_, &PlotsPane::message, status_, [this](const QString& m) { status_->showMessage(m); });
  connect(comparison_, &ComparisonPane::exportRequested, this, [this] { saveComparisonFigure(); });
  connect(params_, &ParamPanel::paramsChanged, this, [this](const ParamValues& v) { session_.live().setParams(v); });
  connect(params_, &ParamPanel::statusMessage, status_, [this](const QString& m) { status_->showMessage(m); });
  connect(teleop_, &TeleopKeys::operatorCommand, this, [this](const Twist& t) { session_.control().operatorCommand(t); });
  connect(teleop_, &TeleopKeys::estopToggleRequested, this, &MainWindow::toggleEstop);
  connect(teleop_, &TeleopKeys::modeRequested, this, &MainWindow::setMode);
  connect(gamepad_, &GamepadPanel::operatorCommand, this, [this](const Twist& t) { session_.control().operatorCommand(t); },
          Qt::DirectConnection);  // from the pad's thread: a busy GUI must not delay a stop
  connect(gamepad_, &GamepadPanel::estopRequested, this, [this] { if (!session_.control().estopped()) toggleEstop(); });
  connection_->setPortLister([] {
    std::vector<SerialPortEntry> out;
    for (const auto& p : robot::listSerialPorts())
      out.push_back({QString::fromStdString(p.name), QString::fromStdString(p.description),
                     QString::fromStdString(p.vidPid())});
    return out;
  });
  connect(connection_, &ConnectionPanel::connectRequested, this, [this](const ConnectionRequest& r) {
    status_->showMessage(tr("connecting to %1 …").arg(r.protocol == "simulator" ? tr("the simulator") : r.uri()), 0);
    session_.connectRobot(r.uri().toStdString(), r.protocol.toStdString());
  });
  connect(connection_, &ConnectionPanel::disconnectRequested, this, [this] { session_.disconnectRobot(); });
  // A failing source or pipeline says so instead of leaving "waiting for frames…".
  connect(&session_, &Session::sessionError, this, [this](const QString& msg) {
    status_->showMessage(msg, 0);
    const bool info = msg.startsWith("source ended") || msg.contains(" reconnected after ");  // a network camera is back
    banner_->showNotice(msg, info ? Banner::Level::Info : Banner::Level::Error);
  });
  connect(&session_, &Session::linkChanged, this, [this](const QString& err) {
    if (err.isEmpty()) status_->showMessage(tr("robot link: %1").arg(QString::fromStdString(session_.linkDescription())));
    else {
      status_->showMessage(tr("robot link failed: %1").arg(err), 15000);
      banner_->showNotice(tr("robot link failed: %1").arg(err));
    }
    refreshStatus();
  });
}

MainWindow::~MainWindow() {
  qApp->removeEventFilter(teleop_);
  delete gamepad_;  // joins the pad's poll thread while the command path (session_) is still ours
}

QList<QWidget*> MainWindow::panes() const { return {camera_, seg_, force_, occupancy_}; }

QString MainWindow::paneName(QWidget* pane) const { return pane ? pane->objectName() : QString(); }

void MainWindow::buildToolbar() {
  auto* tb = addToolBar(tr("Drive"));
  tb->setObjectName("driveToolbar");
  tb->setMovable(false);
  tb->setToolButtonStyle(Qt::ToolButtonTextOnly);
  modes_ = new QActionGroup(this);
  modes_->setExclusive(true);
  const std::pair<DriveMode, QString> defs[] = {
      {DriveMode::Manual, tr("&1 Manual")}, {DriveMode::Assisted, tr("&2 Assisted")}, {DriveMode::Autonomous, tr("&3 Autonomous")}};
  int i = 1;
  for (const auto& [m, text] : defs) {
    auto* a = new QAction(text, this);
    a->setCheckable(true);
    a->setShortcut(QKeySequence(QString::number(i++)));
    a->setShortcutContext(Qt::WidgetShortcut);  // the key itself is handled by TeleopKeys; this shows it in menus
    a->setData(static_cast<int>(m));
    a->setToolTip(m == DriveMode::Manual     ? tr("Operator drives (arrows / WASD)")
                  : m == DriveMode::Assisted ? tr("Operator steers, perception brakes before obstacles")
                                             : tr("The planner chosen by planner.kind drives"));
    modes_->addAction(a);
    tb->addAction(a);
    connect(a, &QAction::triggered, this, [this, m = m] { setMode(m); });
  }
  tb->addSeparator();
  estopAction_ = new QAction(tr("E-STOP (space)"), this);
  estopAction_->setCheckable(true);
  estopAction_->setObjectName("estopAction");
  estopAction_->setToolTip(tr("Emergency stop: latches until released (space toggles)"));
  tb->addAction(estopAction_);
  connect(estopAction_, &QAction::triggered, this, [this](bool) { toggleEstop(); });
  if (auto* w = tb->widgetForAction(estopAction_)) w->setObjectName("estopButton");
  tb->addSeparator();
  record_ = new RecordAction(session_, this);
  tb->addAction(record_);
  if (auto* w = tb->widgetForAction(record_)) {
    w->setObjectName("recordButton");
    w->setMinimumWidth(w->fontMetrics().horizontalAdvance("■ Stop recording  0000 s · 00000 frames") + 16);  // no jumps
  }
  tb->addSeparator();
  addExportActions(tb);
  auto* calib = new QAction(tr("Calibrate camera…"), this);
  calib->setObjectName("calibrateCameraAction");
  calib->setToolTip(tr("Intrinsic calibration from a chessboard shown to the current source"));
  connect(calib, &QAction::triggered, this, &MainWindow::openCalibrationWizard);
  tb->addAction(calib);
  for (QAction* a : tb->actions())
    if (auto* w = tb->widgetForAction(a)) w->setFocusPolicy(Qt::NoFocus);
}

// Screenshots, the comparison and report figures, video, the screenshot folder.
void MainWindow::addExportActions(QToolBar* tb) {
  auto* shot = new QAction(tr("Screenshot (F12)"), this);
  shot->setShortcut(QKeySequence(Qt::Key_F12));
  shot->setToolTip(tr("Save the whole window as PNG into the screenshot folder"));
  connect(shot, &QAction::triggered, this, [this] { saveWindowScreenshot(); });
  tb->addAction(shot);
  auto* paneShot = new QAction(tr("Pane under cursor (Shift+F12)"), this);
  paneShot->setShortcut(QKeySequence(QStringLiteral("Shift+F12")));
  connect(paneShot, &QAction::triggered, this, &MainWindow::savePaneUnderCursor);
  addAction(paneShot);  // shortcut only, the toolbar stays short
  auto* cmp = new QAction(tr("Comparison figure (Ctrl+F12)"), this);
  cmp->setObjectName("comparisonAction");
  cmp->setShortcut(QKeySequence(QStringLiteral("Ctrl+F12")));
  cmp->setToolTip(tr("Save the method comparison of the current frame (input, each enabled detector, fused mask) "
                     "as one PNG into the screenshot folder"));
  connect(cmp, &QAction::triggered, this, [this] { saveComparisonFigure(); });
  tb->addAction(cmp);
  auto* report = new QAction(tr("Report figure (Ctrl+Shift+F12)"), this);
  report->setObjectName("reportAction");
  report->setShortcut(QKeySequence(QStringLiteral("Ctrl+Shift+F12")));
  report->setToolTip(tr("The four panes at 2x with the changed parameters, source, time and version: PNG + PDF "
                        "into the screenshot folder, and a copy on the clipboard"));
  connect(report, &QAction::triggered, this, [this] { saveReportFigure(); });
  tb->addAction(report);
  videoAction_ = new QAction(tr("Video"), this);
  videoAction_->setObjectName("videoAction");
  videoAction_->setCheckable(true);
  videoAction_->setToolTip(tr("Record the window to MP4 at the frame rate into the screenshot folder; "
                              "a pane's context menu records that pane"));
  connect(videoAction_, &QAction::triggered, this, [this] { toggleVideo(); });
  tb->addAction(videoAction_);
  auto* folder = new QAction(tr("Folder…"), this);
  folder->setToolTip(tr("Choose the screenshot folder"));
  connect(folder, &QAction::triggered, this, [this] {
    const QString d = QFileDialog::getExistingDirectory(this, tr("Screenshot folder"), shotDir_);
    if (!d.isEmpty()) {
      shotDir_ = d;
      status_->showMessage(tr("screenshots go to %1").arg(d));
    }
  });
  tb->addAction(folder);
}

void MainWindow::buildFileMenu() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  auto* open = file->addAction(tr("Open recording…"), this, &MainWindow::askOpenRecording, QKeySequence::Open);
  open->setObjectName("openRecordingAction");
  open->setToolTip(tr("Play a recording folder (as --source DIR) in place of the current source"));
  file->addSeparator();
  file->addAction(tr("Quit"), this, &QWidget::close, QKeySequence::Quit);
}

void MainWindow::askOpenRecording() {
  const QString dir = chooseFolder_ ? chooseFolder_()
                                    : QFileDialog::getExistingDirectory(this, tr("Open recording"), QDir::homePath());
  if (!dir.isEmpty()) emit openRecordingRequested(dir);
}

void MainWindow::buildRecordReplay() {
  banner_ = Banner::addToWindow(this);
  for (const std::string& w : session_.live().warnings()) banner_->showNotice(QString::fromStdString(w), Banner::Level::Warning);
  connect(record_, &RecordAction::message, this, [this](const QString& m, bool isError) {
    status_->showMessage(m, isError ? 0 : 10000);
    if (isError) banner_->showNotice(m);
  });
  if (auto* replay = session_.live().replay()) {
    timeline_ = new Timeline(*replay);
    auto* bar = new QToolBar(tr("Timeline"), this);
    bar->setObjectName("timelineToolbar");
    bar->setMovable(false);
    bar->addWidget(timeline_);
    addToolBar(Qt::BottomToolBarArea, bar);
  }
}

void MainWindow::showResult(const FrameResultPtr& r) {
  if (!r) return;
  camera_->showResult(r);
  latest_ = r;
  seg_->showResult(r);
  comparison_->showResult(r);
  force_->showResult(r);
  occupancy_->showResult(r);
  status_->showResult(*r);
  if (wizard_) wizard_->setFrame(r->frame.image);
  ++shown_;
  emit resultShown(r->frame.seq);
}

CalibrationWizard* MainWindow::openCalibrationWizard() {
  if (!wizard_) {
    wizard_ = new CalibrationWizard(this);
    wizard_->setAttribute(Qt::WA_DeleteOnClose);
    wizard_->setCamera(session_.camera());
  }
  wizard_->show();
  wizard_->raise();
  return wizard_;
}

void MainWindow::setMode(DriveMode m) {
  session_.control().setMode(m);
  for (QAction* a : modes_->actions()) a->setChecked(a->data().toInt() == static_cast<int>(m));
  status_->setMode(m);
}

void MainWindow::toggleEstop() {
  ControlLoop& c = session_.control();
  if (c.estopped()) c.releaseEstop();
  else {
    c.engageEstop();
    if (auto l = c.link()) l->estop();
    gamepad_->estopEngaged();  // its deadman must be let go before it drives again
  }
  refreshStatus();
}

void MainWindow::refreshStatus() {
  ControlLoop& c = session_.control();
  const bool on = c.estopped();
  estopAction_->setChecked(on);
  estopAction_->setText(on ? tr("E-STOP ENGAGED — space releases") : tr("E-STOP (space)"));
  if (auto* tb = findChild<QToolBar*>("driveToolbar"))
    if (auto* w = tb->widgetForAction(estopAction_))
      w->setStyleSheet(on ? "QToolButton{background:#c62828;color:white;font-weight:bold;padding:3px 10px;}"
                          : "QToolButton{color:#c62828;font-weight:bold;padding:3px 10px;}");
  camera_->setEstop(on);
  status_->setEstop(on);
  const ArbiterOutput out = c.lastOutput();
  force_->setSentCommand(out.command, QString::fromStdString(out.reason));
  if (auto l = c.link()) {
    const RobotStatus s = l->status();
    status_->setLink(s, QString::fromStdString(session_.linkDescription()));
    connection_->showStatus(s, QString::fromStdString(session_.linkDescription()));
  } else {
    RobotStatus none;
    none.error = "no robot connected";
    status_->setLink(none, tr("none"));
    connection_->showStatus(none);
  }
  const session::SessionStatus st = session_.status();
  status_->setCollisions(st.simulated ? st.collisions : -1, st.simTime_s);
  const std::string err = session_.captureError();
  if (!err.empty() && statusBar()->currentMessage().isEmpty()) status_->showMessage(QString::fromStdString(err), 0);
}

QString MainWindow::saveWindowScreenshot(const QString& path) {
  const QString p = path.isEmpty() ? QDir(shotDir_).filePath(screenshotFileName(QDateTime::currentDateTime())) : path;
  const QString err = saveWidgetPng(this, p);
  if (!err.isEmpty()) {
    status_->showMessage(tr("screenshot not saved: %1").arg(err));
    return {};
  }
  status_->showMessage(tr("screenshot saved: %1").arg(p));
  emit screenshotSaved(p);
  return p;
}

QString MainWindow::savePaneScreenshot(QWidget* pane, const QString& path) {
  if (!pane || !panes().contains(pane)) {
    status_->showMessage(tr("no pane to capture"));
    return {};
  }
  const QString p =
      path.isEmpty() ? QDir(shotDir_).filePath(screenshotFileName(QDateTime::currentDateTime(), paneName(pane))) : path;
  const QString err = saveWidgetPng(pane, p);
  if (!err.isEmpty()) {
    status_->showMessage(tr("pane screenshot not saved: %1").arg(err));
    return {};
  }
  status_->showMessage(tr("pane saved: %1").arg(p));
  emit screenshotSaved(p);
  return p;
}

QString MainWindow::saveComparisonFigure(const QString& path) {
  const QImage fig = latest_ ? renderComparisonFigure(*latest_) : QImage();
  if (fig.isNull()) {
    status_->showMessage(tr("comparison not saved: no frame yet"));
    return {};
  }
  const QString p =
      path.isEmpty() ? QDir(shotDir_).filePath(screenshotFileName(QDateTime::currentDateTime(), "comparison")) : path;
  const QFileInfo fi(p);
  if (!fi.absoluteDir().exists()) {
    status_->showMessage(tr("comparison not saved: folder does not exist: %1").arg(fi.absolutePath()));
    return {};
  }
  if (!fig.save(p, "PNG")) {
    status_->showMessage(tr("comparison not saved: could not write %1").arg(p));
    return {};
  }
  status_->showMessage(tr("comparison saved: %1").arg(p));
  emit screenshotSaved(p);
  return p;
}

QString MainWindow::saveReportFigure(const QString& path) {
  QList<QPair<QString, QWidget*>> grid;
  for (QWidget* p : panes()) grid.append({paneName(p), p});
  const ReportFigureInput in =
      collectReportInput(grid, session_.worker().params(), QString::fromStdString(session_.sourceDescription()));
  const QString p =
      path.isEmpty() ? QDir(shotDir_).filePath(screenshotFileName(QDateTime::currentDateTime(), "report")) : path;
  QString pdf;
  if (const QString err = gui::saveReportFigure(in, p, &pdf); !err.isEmpty()) {
    status_->showMessage(tr("report figure not saved: %1").arg(err));
    return {};
  }
  status_->showMessage(tr("report figure saved: %1 and %2 (copied to the clipboard)").arg(p, QFileInfo(pdf).fileName()));
  emit screenshotSaved(p);
  return p;
}

QString MainWindow::toggleVideo(QWidget* target, const QString& path) {
  if (video_->recording()) {
    const quint64 n = video_->framesWritten(), dropped = video_->framesDropped();
    const QString p = video_->stop();
    videoAction_->setChecked(false);
    status_->showMessage(tr("video saved: %1 (%2 frames, %3 dropped)").arg(p).arg(n).arg(dropped));
    return p;
  }
  QString p = path;
  if (p.isEmpty()) {
    const QString name = screenshotFileName(QDateTime::currentDateTime(), target ? paneName(target) + "-video" : "video");
    p = QDir(shotDir_).filePath(name.chopped(4) + ".mp4");
  }
  const double fps = status_->frameRate_hz() >= 1 ? std::round(status_->frameRate_hz()) : 10.0;
  if (const QString err = video_->start(target ? target : this, p, fps); !err.isEmpty()) {
    videoAction_->setChecked(false);
    status_->showMessage(tr("video not started: %1").arg(err));
    return {};
  }
  videoAction_->setChecked(true);
  status_->showMessage(tr("recording video at %1 fps to %2 (Video again stops)").arg(fps).arg(p), 0);
  return p;
}

QString MainWindow::savePaneUnderCursor() {
  for (QWidget* p : panes())
    if (p->rect().contains(p->mapFromGlobal(QCursor::pos()))) return savePaneScreenshot(p);
  status_->showMessage(tr("move the mouse over a pane, then press Shift+F12"));
  return {};
}

}  // namespace sightline::gui
