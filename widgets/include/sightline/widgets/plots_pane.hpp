#pragma once
// Plots over time (issue 11): per-stage milliseconds, frame rate, nearest
// obstacle range, commanded vs measured v and ω, battery voltage and the age
// of the robot link's last packet, over the last 60 s. Pausable (a paused pane
// ignores new samples, so what is shown is what is exported), exportable as
// CSV and PNG. Drawn with QPainter: no plotting dependency.
//
// Two streams feed it: each FrameResult the window shows (stages, fps,
// nearest range) and a 10 Hz sample of the control loop and the link
// (commanded / measured velocity, battery, link age), because those change
// between frames and are not part of a FrameResult.
#include <QImage>
#include <QString>
#include <QTimer>
#include <QWidget>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sightline/common/types.hpp"
#include "sightline/pipeline/frame_result.hpp"

class QPainter;
class QPushButton;

namespace sightline::gui {

class Session;

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

struct PlotFrameRow {
  double t_s = 0;  // monotonicSeconds() when the frame was published
  double fps = kNoValue, nearest_m = kNoValue;
  std::vector<std::pair<std::string, double>> stages_ms;  // as in FrameResult::timings_ms
};

struct PlotLinkRow {
  double t_s = 0;
  Twist commanded;                // what the control loop last sent
  std::optional<Twist> measured;  // the link's odometry velocity, if any
  double battery_v = kNoValue, linkAge_ms = kNoValue;
};

// The ring buffer: rows older than `window_s` before the newest are dropped
// (and at most `maxRows` of each kind are kept, whatever the rate).
class PlotHistory {
 public:
  explicit PlotHistory(double window_s = 60.0, std::size_t maxRows = 12000);
  void addFrame(const FrameResult& r);  // fps from the spacing of recent frames
  void addFrame(PlotFrameRow row);
  void addLink(const PlotLinkRow& row);
  void clear();
  double window_s() const { return window_s_; }
  const std::deque<PlotFrameRow>& frames() const { return frames_; }
  const std::deque<PlotLinkRow>& links() const { return links_; }
  double newest_s() const;  // NaN when empty
  double oldest_s() const;
  // Stage names in order of first appearance ("total" included).
  std::vector<std::string> stageNames() const;
  // One row per sample in time order; `kind` is "frame" or "link"; empty cells
  // for what a row does not carry. t_s counts from the oldest row shown.
  std::vector<std::string> csvColumns() const;
  std::string csv() const;

 private:
  void trim(double newest);
  double window_s_;
  std::size_t maxRows_;
  std::deque<PlotFrameRow> frames_;
  std::deque<PlotLinkRow> links_;
};

class PlotsPane : public QWidget {
  Q_OBJECT
 public:
  explicit PlotsPane(QWidget* parent = nullptr);
  // Samples the session's control loop and link at 10 Hz (frames come through addResult).
  void attach(Session& session);
  const PlotHistory& history() const { return history_; }
  bool paused() const { return paused_; }
  // Each returns an error message naming the path, or empty on success.
  QString saveCsv(const QString& path) const;
  QString savePng(const QString& path, double scale = 2.0) const;
  // The plots alone (no buttons) at `logical` size and `scale` device pixels per unit.
  QImage render(QSize logical, double scale = 2.0) const;
  // The folder the export dialogs open in.
  void setExportFolder(const QString& dir) { exportDir_ = dir; }

 public slots:
  void addResult(const sightline::FrameResultPtr& r);
  void addLinkSample(const sightline::gui::PlotLinkRow& row);
  void setPaused(bool on);

 signals:
  void exported(const QString& path);
  void message(const QString& text);

 private:
  friend class PlotCanvas;
  void paintPlots(QPainter& p, const QRectF& area) const;
  PlotHistory history_;
  bool paused_ = false, dirty_ = false;
  QWidget* canvas_;
  QPushButton* pause_;
  QTimer repaint_, sample_;
  QString exportDir_;
};

}  // namespace sightline::gui
