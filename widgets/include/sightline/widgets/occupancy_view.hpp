#pragma once
// Pane 4: the robot-centred bird's-eye occupancy grid drawn with VTK — the grid
// as a coloured image plane, labelled range rings, the robot footprint, the
// contacts and Li et al.'s wall lines on the floor, with a colour legend.
#include <QList>
#include <QWidget>

#include <vtkSmartPointer.h>

#include "sightline/pipeline/frame_result.hpp"

class QLabel;
class QVTKOpenGLNativeWidget;
class vtkGenericOpenGLRenderWindow;
class vtkRenderer;
class vtkImageData;
class vtkImageActor;
class vtkPolyData;
class vtkActor;
class vtkRegularPolygonSource;

namespace sightline::gui {

class OccupancyView : public QWidget {
  Q_OBJECT
 public:
  explicit OccupancyView(QWidget* parent = nullptr);
  ~OccupancyView() override;
  void setRobotRadius(double r_m);
  void setRangeScale(double far_m) { far_m_ = far_m; }
  void showResult(const FrameResultPtr& r);
  int renderedFrames() const { return rendered_; }
  // Wall lines (Li et al.) drawn on the floor in the last frame: those with both ends on the floor.
  int wallLinesShown() const { return wallCount_; }
  QVTKOpenGLNativeWidget* vtkWidget() const { return vtk_; }
  // The range-ring labels ("0.5 m", ...) and the colour legend drawn over the view.
  const QList<QLabel*>& ringLabels() const { return ringLabels_; }
  QLabel* legend() const { return legend_; }
  // The nearest obstacle contact in map (odometry) coordinates, by Li et al.'s
  // eqs 12-15 from the frame's odometry pose (top-left of the view).
  QLabel* mapReadout() const { return mapReadout_; }
  QSize sizeHint() const override { return {480, 360}; }
  QSize minimumSizeHint() const override { return {200, 150}; }

 protected:
  bool eventFilter(QObject* watched, QEvent* e) override;

 private:
  void addOverlayLabels();
  void addRobotActors();
  void placeRingLabels();
  void updateGrid(const OccupancyGrid& g);
  void updateContacts(const FrameResult& r);
  void updateWalls(const FrameResult& r);
  void updateRings(double size_m);
  void updateMapReadout(const FrameResult& r);
  QVTKOpenGLNativeWidget* vtk_;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkImageData> gridImage_;
  vtkSmartPointer<vtkImageActor> gridActor_;
  vtkSmartPointer<vtkPolyData> contacts_;
  vtkSmartPointer<vtkActor> contactsActor_;
  vtkSmartPointer<vtkPolyData> rings_;
  vtkSmartPointer<vtkPolyData> walls_;
  vtkSmartPointer<vtkRegularPolygonSource> footprint_;
  double far_m_ = 3.0;
  double gridSize_m_ = -1, gridRes_m_ = -1;
  double viewCentre_m_ = 1.0, viewHalfHeight_m_ = 1.6;  // the camera's forward centre and parallel scale
  QList<QLabel*> ringLabels_;
  QLabel* legend_ = nullptr;
  QLabel* mapReadout_ = nullptr;
  int rendered_ = 0;
  int wallCount_ = 0;
};

}  // namespace sightline::gui
