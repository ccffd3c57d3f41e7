#pragma once
// Arranges the four panes, the parameter and connection docks, the toolbar and
// the status bar around one Session. Logic lives in the panes and in core.
#include <functional>

#include <QMainWindow>
#include <QPointer>

#include "sightline/control/arbiter.hpp"
#include "sightline/pipeline/frame_result.hpp"

class QAction;
class QActionGroup;
class QTabWidget;
class QTimer;
class QToolBar;

namespace sightline::gui {

class Session;
class CameraPane;
class SegmentationPane;
class ComparisonPane;
class ForcePane;
class OccupancyView;
class ParamPanel;
class ConnectionPanel;
class StatusPanel;
class TeleopKeys;
class Banner;
class Timeline;
class RecordAction;
class GamepadPanel;
class PlotsPane;
class VideoExport;
class CalibrationWizard;
class AbView;
class CameraControlsPanel;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(Session& session, QWidget* parent = nullptr);
  ~MainWindow() override;

  CameraPane* cameraPane() const { return camera_; }
  SegmentationPane* segmentationPane() const { return seg_; }
  ComparisonPane* comparisonPane() const { return comparison_; }
  AbView* abView() const { return ab_; }  // the "A/B" tab: a second preset on the same frames
  // The tabs "Segmentation" | "Comparison" that share the top-right place.
  QTabWidget* segmentationTabs() const { return segTabs_; }
  ForcePane* forcePane() const { return force_; }
  OccupancyView* occupancyView() const { return occupancy_; }
  ParamPanel* paramPanel() const { return params_; }
  ConnectionPanel* connectionPanel() const { return connection_; }
  StatusPanel* statusPanel() const { return status_; }
  TeleopKeys* teleop() const { return teleop_; }
  Banner* banner() const { return banner_; }
  RecordAction* recordAction() const { return record_; }
  Timeline* timeline() const { return timeline_; }  // nullptr unless the source is a recording or image folder
  GamepadPanel* gamepadPanel() const { return gamepad_; }
  PlotsPane* plotsPane() const { return plots_; }
  CameraControlsPanel* cameraControls() const { return cameraControls_; }  // V4L2 controls of a local camera
  VideoExport* videoExport() const { return video_; }
  QList<QWidget*> panes() const;
  std::uint64_t shownCount() const { return shown_; }

  void setScreenshotFolder(const QString& dir) { shotDir_ = dir; }
  QString screenshotFolder() const { return shotDir_; }

 public slots:
  void showResult(const sightline::FrameResultPtr& r);
  void setMode(sightline::DriveMode m);
  void toggleEstop();
  // Save to `path`, or to a timed name in the screenshot folder if empty.
  // Return the path written, or empty (the reason goes to the status bar).
  QString saveWindowScreenshot(const QString& path = {});
  QString savePaneScreenshot(QWidget* pane, const QString& path = {});
  QString savePaneUnderCursor();
  // The method comparison of the latest frame (input, each enabled detector,
  // fused mask) at full resolution as one PNG; timed "-comparison" name if empty.
  QString saveComparisonFigure(const QString& path = {});
  // The report figure (four panes at 2x, changed parameters, source, time,
  // version) as PNG + PDF, also copied to the clipboard; timed "-report" name if empty.
  QString saveReportFigure(const QString& path = {});
  // Starts recording `target` (the window if null) to MP4 at the current frame
  // rate, or stops a running recording. Returns the file's path, or empty.
  QString toggleVideo(QWidget* target = nullptr, const QString& path = {});
  // "Calibrate camera…": opens (or raises) the calibration wizard, fed the shown frames.
  CalibrationWizard* openCalibrationWizard();
  // File → Open recording…: asks for a folder (the chooser below), then emits
  // openRecordingRequested; whoever owns the session replaces it (SessionHost).
  void askOpenRecording();

 public:
  // The folder chooser of File → Open recording… (a QFileDialog unless replaced, e.g. by a test).
  void setFolderChooser(std::function<QString()> chooser) { chooseFolder_ = std::move(chooser); }

 signals:
  void resultShown(quint64 seq);
  void screenshotSaved(const QString& path);
  void openRecordingRequested(const QString& dir);

 private:
  void buildPanes();
  void buildDocks();
  void buildPaneMenus();
  void connectSignals();
  void buildToolbar();
  void addExportActions(QToolBar* tb);
  void buildRecordReplay();  // notices banner, replay timeline, record messages
  void buildFileMenu();
  void refreshStatus();
  QString paneName(QWidget* pane) const;
  Session& session_;
  CameraPane* camera_;
  SegmentationPane* seg_;
  ComparisonPane* comparison_;
  AbView* ab_;
  QTabWidget* segTabs_;
  ForcePane* force_;
  OccupancyView* occupancy_;
  ParamPanel* params_;
  ConnectionPanel* connection_;
  StatusPanel* status_;
  TeleopKeys* teleop_;
  Banner* banner_ = nullptr;
  RecordAction* record_ = nullptr;
  Timeline* timeline_ = nullptr;
  GamepadPanel* gamepad_;
  PlotsPane* plots_;
  CameraControlsPanel* cameraControls_;
  VideoExport* video_;
  QAction* videoAction_ = nullptr;
  QActionGroup* modes_ = nullptr;
  QAction* estopAction_ = nullptr;
  QTimer* statusTimer_;
  QString shotDir_;
  FrameResultPtr latest_;
  QPointer<CalibrationWizard> wizard_;
  std::uint64_t shown_ = 0;
  std::function<QString()> chooseFolder_;
};

}  // namespace sightline::gui
