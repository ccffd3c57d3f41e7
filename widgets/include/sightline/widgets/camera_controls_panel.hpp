#pragma once
// The camera controls panel (issue 11, V4L2 controls): auto exposure, auto
// white balance, exposure, white balance, gain, frame size and rate of a local
// camera, through the CameraControls interface (a real V4L2 device via
// cv::VideoCapture, or a test's fake). Every change is read back; a property
// the device refuses is marked "not supported" on its row and in a message.
#include <map>
#include <memory>

#include <QWidget>

#include "sightline/pipeline/frame_source_controls.hpp"

class QFormLayout;
class QLabel;
class QPushButton;

namespace sightline::gui {

class CameraControlsPanel : public QWidget {
  Q_OBJECT
 public:
  explicit CameraControlsPanel(QWidget* parent = nullptr);
  // nullptr: no local camera; `why` says what the source is instead.
  void setControls(std::shared_ptr<CameraControls> controls, const QString& why = {});
  bool hasControls() const { return controls_ != nullptr; }
  // The editor of a property (QCheckBox, QDoubleSpinBox or QComboBox; frame
  // size is under cv::CAP_PROP_FRAME_WIDTH); and the note on its row.
  QWidget* editorFor(int property) const;
  QString noteFor(int property) const;

 public slots:
  // Reads every property back from the device into the panel.
  void refresh();
  // Sets one property and reads it back: "" when the device took it, else what went wrong.
  QString apply(int property, double value);
  QString applyFrameSize(int width, int height);
  // Auto exposure and auto white balance off (what a colour floor model needs).
  void fixForFloorModel();

 signals:
  void message(const QString& text);

 private:
  struct Row {
    QString name;
    QWidget* editor = nullptr;
    QLabel* note = nullptr;
    bool toggle = false;
  };
  void addRow(QFormLayout* form, int property, const QString& name, QWidget* editor, bool toggle = false);
  void setNote(int property, const QString& text, bool bad);
  void showValue(int property, double value);
  QString readBack(int property, double asked);
  std::shared_ptr<CameraControls> controls_;
  std::map<int, Row> rows_;
  QLabel* device_;
  QPushButton *read_, *fix_;
};

}  // namespace sightline::gui
