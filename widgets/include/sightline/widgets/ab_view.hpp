#pragma once
// The A/B view (issue 11, tuning on replay): two presets on the same frames.
// A is what the session runs (the current sliders); B is a second core
// Pipeline with its own parameters (a preset file, or a snapshot of the
// sliders) that runs on a thread of its own on the frames the session shows,
// newest first, so the GUI never waits for it. The pane shows both
// segmentations side by side, each with its obstacle fraction and nearest
// range, and a difference image (magenta: obstacle in A only, cyan: in B only).
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "sightline/geometry/camera_model.hpp"
#include "sightline/pipeline/frame_result.hpp"
#include "sightline/widgets/image_pane.hpp"

class QToolButton;

namespace sightline::gui {

// What one segmentation says, in the numbers the A/B view prints.
struct AbSummary {
  double obstacleFraction = 0;  // obstacle pixels / all pixels of the mask
  double nearest_m = -1;        // nearest floor contact that hit something (-1 = none)
};
AbSummary summarize(const FrameResult& r);
// The share of pixels whose obstacle/floor call differs (0 if the masks do not match in size).
double maskDifference(const cv::Mat1b& a, const cv::Mat1b& b);

class AbView : public ImagePane {
  Q_OBJECT
 public:
  AbView(const CameraModel& camera, const ParamValues& initialB, QWidget* parent = nullptr);
  ~AbView() override;  // joins the B thread

  // The B side: a preset file ("" or why not), or these values with a name.
  QString loadPresetB(const QString& path);
  void setParamsB(const ParamValues& values, const QString& name);
  ParamValues paramsB() const;
  QString nameB() const { return nameB_; }

  // The newest A result with its B result (nullptr until B ran on a frame).
  const FrameResultPtr& resultA() const { return shownA_; }
  const FrameResultPtr& resultB() const { return shownB_; }
  QString captionA() const { return captionA_; }
  QString captionB() const { return captionB_; }
  QString captionDiff() const { return captionDiff_; }

 public slots:
  // A session result (A); B is run on its frame while the view is visible.
  void showResult(const sightline::FrameResultPtr& r);
  // "B = sliders": B takes A's current parameters.
  void copySlidersToB();

 signals:
  // B finished a frame (on the GUI thread).
  void compared(quint64 seq);
  void message(const QString& text);

 protected:
  void resizeEvent(QResizeEvent*) override;
  void showEvent(QShowEvent*) override;

 private:
  void submit();
  void run();
  void finished(const FrameResultPtr& a, const FrameResultPtr& b, const QString& error);
  void rebuild();
  QToolButton *load_, *copy_;
  QString nameB_;
  FrameResultPtr latestA_, shownA_, shownB_;
  QString captionA_, captionB_, captionDiff_, errorB_;
  // The B thread: the newest job wins.
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::optional<std::pair<FrameResultPtr, ParamValues>> job_;
  ParamValues paramsB_;
  CameraModel camera_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace sightline::gui
