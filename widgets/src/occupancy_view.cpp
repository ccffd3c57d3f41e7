#include "sightline/widgets/occupancy_view.hpp"

#include <cmath>

#include <QEvent>
#include <QLabel>
#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageActor.h>
#include <vtkImageData.h>
#include <vtkImageMapper3D.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRegularPolygonSource.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include "sightline/geometry/four_spot.hpp"
#include "sightline/widgets/image_convert.hpp"

// View coordinates: VTK X = -y (robot's right is screen right), VTK Y = x (forward is up).
namespace sightline::gui {

OccupancyView::OccupancyView(QWidget* parent) : QWidget(parent) {
  setObjectName("occupancy");
  auto* lay = new QVBoxLayout(this);
  lay->setContentsMargins(0, 0, 0, 0);
  lay->setSpacing(0);
  auto* title = new QLabel(tr("Bird's-eye occupancy"), this);
  title->setStyleSheet("QLabel{background:#2c3038;color:#e6e8ec;font-weight:bold;padding-left:8px;}");
  title->setFixedHeight(20);
  lay->addWidget(title);
  vtk_ = new QVTKOpenGLNativeWidget(this);
  vtk_->setFocusPolicy(Qt::NoFocus);
  lay->addWidget(vtk_, 1);

  window_ = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  vtk_->setRenderWindow(window_);
  renderer_ = vtkSmartPointer<vtkRenderer>::New();
  renderer_->SetBackground(0.094, 0.102, 0.118);
  window_->AddRenderer(renderer_);

  gridImage_ = vtkSmartPointer<vtkImageData>::New();
  gridActor_ = vtkSmartPointer<vtkImageActor>::New();
  gridActor_->GetMapper()->SetInputData(gridImage_);
  gridActor_->InterpolateOff();
  gridActor_->VisibilityOff();
  renderer_->AddActor(gridActor_);

  rings_ = vtkSmartPointer<vtkPolyData>::New();
  auto ringMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  ringMapper->SetInputData(rings_);
  auto ringActor = vtkSmartPointer<vtkActor>::New();
  ringActor->SetMapper(ringMapper);
  ringActor->GetProperty()->SetColor(0.35, 0.55, 0.75);
  ringActor->GetProperty()->SetOpacity(0.6);
  ringActor->SetPosition(0, 0, 0.01);
  renderer_->AddActor(ringActor);

  addRobotActors();

  contacts_ = vtkSmartPointer<vtkPolyData>::New();
  auto cMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  cMapper->SetInputData(contacts_);
  cMapper->SetScalarModeToUsePointData();
  contactsActor_ = vtkSmartPointer<vtkActor>::New();
  contactsActor_->SetMapper(cMapper);
  contactsActor_->GetProperty()->SetPointSize(5);
  contactsActor_->GetProperty()->SetRenderPointsAsSpheres(true);
  renderer_->AddActor(contactsActor_);

  // Li et al.'s Hough wall lines on the floor (seed 001 §II.5), magenta like on the camera pane.
  walls_ = vtkSmartPointer<vtkPolyData>::New();
  auto wMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  wMapper->SetInputData(walls_);
  auto wActor = vtkSmartPointer<vtkActor>::New();
  wActor->SetMapper(wMapper);
  wActor->GetProperty()->SetColor(1.0, 0.24, 0.86);
  wActor->GetProperty()->SetLineWidth(3);
  renderer_->AddActor(wActor);

  vtkCamera* cam = renderer_->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetPosition(0, viewCentre_m_, 10);
  cam->SetFocalPoint(0, viewCentre_m_, 0);
  cam->SetViewUp(0, 1, 0);
  cam->SetParallelScale(viewHalfHeight_m_);

  addOverlayLabels();
  vtk_->installEventFilter(this);
  updateRings(4.0);
}

// The legend over the bottom-left corner and the map-coordinate readout top left.
void OccupancyView::addOverlayLabels() {
  legend_ = new QLabel(vtk_);
  legend_->setObjectName("occupancyLegend");
  legend_->setTextFormat(Qt::RichText);
  const auto swatch = [](const char* colour, const QString& text) {
    return QString("<span style='color:%1'>&#9632;</span>&nbsp;%2").arg(colour, text);
  };
  legend_->setText(swatch("#c4cec8", tr("free")) + "&nbsp;&nbsp;" + swatch("#d23232", tr("obstacle")) +
                   "&nbsp;&nbsp;" + swatch("#424650", tr("unknown")) + "<br>" +
                   swatch("#ff8c28", tr("contacts (near red, far green)")) + "&nbsp;&nbsp;" +
                   swatch("#408cff", tr("robot")));
  legend_->setStyleSheet("QLabel{background:rgba(24,26,30,200);color:#e6e8ec;padding:2px 6px;font-size:11px;}");
  legend_->adjustSize();
  mapReadout_ = new QLabel(vtk_);
  mapReadout_->setObjectName("occupancyMapReadout");
  mapReadout_->setStyleSheet(legend_->styleSheet());
  mapReadout_->setToolTip(tr("Li et al. (seed 001) eqs 12-15: the obstacle's map coordinates from the robot's "
                             "odometry pose and the obstacle's distance ahead and to the side"));
  mapReadout_->move(4, 4);
}

bool OccupancyView::eventFilter(QObject* watched, QEvent* e) {
  if (watched == vtk_ && e->type() == QEvent::Resize) placeRingLabels();
  return QWidget::eventFilter(watched, e);
}

// Ring labels where each ring crosses the 30° line right of straight ahead
// (orthographic view: metres to pixels by the camera's parallel scale), and
// the legend in the bottom-left corner.
void OccupancyView::placeRingLabels() {
  const double w = vtk_->width(), h = vtk_->height();
  const double pxPerM = h / (2 * viewHalfHeight_m_);
  for (int k = 0; k < ringLabels_.size(); ++k) {
    QLabel* l = ringLabels_[k];
    const double r = 0.5 * (k + 1);
    const double X = r * std::sin(M_PI / 6), Y = r * std::cos(M_PI / 6);
    const int px = static_cast<int>(std::lround(w / 2 + X * pxPerM)) + 2;
    const int py = static_cast<int>(std::lround(h / 2 - (Y - viewCentre_m_) * pxPerM)) - l->height() / 2;
    l->move(px, py);
    l->setVisible(px >= 0 && py >= 0 && px + l->width() <= w && py + l->height() <= h);
  }
  if (legend_) {
    legend_->adjustSize();
    legend_->move(4, static_cast<int>(h) - legend_->height() - 4);
    legend_->setVisible(legend_->width() + 8 <= w);  // a very narrow pane: no legend rather than a cut one
  }
}

// The robot: its footprint disc and a heading tick.
void OccupancyView::addRobotActors() {
  footprint_ = vtkSmartPointer<vtkRegularPolygonSource>::New();
  footprint_->SetNumberOfSides(40);
  footprint_->SetRadius(0.12);
  footprint_->SetCenter(0, 0, 0.02);
  auto fpMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  fpMapper->SetInputConnection(footprint_->GetOutputPort());
  auto fpActor = vtkSmartPointer<vtkActor>::New();
  fpActor->SetMapper(fpMapper);
  fpActor->GetProperty()->SetColor(0.25, 0.55, 1.0);
  fpActor->GetProperty()->SetOpacity(0.85);
  renderer_->AddActor(fpActor);
  // Heading tick of the footprint.
  auto heading = vtkSmartPointer<vtkPolyData>::New();
  {
    auto pts = vtkSmartPointer<vtkPoints>::New();
    pts->InsertNextPoint(0, 0, 0.03);
    pts->InsertNextPoint(0, 0.2, 0.03);
    auto lines = vtkSmartPointer<vtkCellArray>::New();
    const vtkIdType ids[2] = {0, 1};
    lines->InsertNextCell(2, ids);
    heading->SetPoints(pts);
    heading->SetLines(lines);
  }
  auto hMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  hMapper->SetInputData(heading);
  auto hActor = vtkSmartPointer<vtkActor>::New();
  hActor->SetMapper(hMapper);
  hActor->GetProperty()->SetColor(1, 1, 1);
  hActor->GetProperty()->SetLineWidth(3);
  renderer_->AddActor(hActor);
}

OccupancyView::~OccupancyView() = default;

void OccupancyView::setRobotRadius(double r_m) {
  if (r_m > 0) footprint_->SetRadius(r_m);
}

void OccupancyView::updateRings(double size_m) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  const int n = 96;
  for (double r = 0.5; r <= size_m / 2 + 1e-9; r += 0.5) {
    const vtkIdType first = pts->GetNumberOfPoints();
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n;
      pts->InsertNextPoint(r * std::cos(a), r * std::sin(a), 0);
    }
    lines->InsertNextCell(n + 1);
    for (int i = 0; i <= n; ++i) lines->InsertCellPoint(first + (i % n));
  }
  rings_->SetPoints(pts);
  rings_->SetLines(lines);
  rings_->Modified();
  const int rings = static_cast<int>(std::floor(size_m / 2 / 0.5 + 1e-9));
  while (ringLabels_.size() > rings) delete ringLabels_.takeLast();
  while (ringLabels_.size() < rings) {
    auto* l = new QLabel(QString("%1 m").arg(0.5 * (ringLabels_.size() + 1), 0, 'g', 3), vtk_);
    l->setStyleSheet("QLabel{background:rgba(24,26,30,150);color:#a9c8ea;font-size:10px;padding:0 2px;}");
    l->adjustSize();
    ringLabels_.append(l);
  }
  placeRingLabels();
}

void OccupancyView::updateGrid(const OccupancyGrid& g) {
  const cv::Mat1b& cells = g.cells();
  if (cells.empty()) {
    gridActor_->VisibilityOff();
    return;
  }
  const int n = cells.rows;
  if (g.size_m() != gridSize_m_ || g.resolution_m() != gridRes_m_ || gridImage_->GetDimensions()[0] != cells.cols) {
    gridSize_m_ = g.size_m();
    gridRes_m_ = g.resolution_m();
    gridImage_->SetDimensions(cells.cols, n, 1);
    gridImage_->SetSpacing(g.resolution_m(), g.resolution_m(), 1);
    // Cell (row 0, col 0) is the far-left corner; VTK's (0,0) is bottom-left.
    gridImage_->SetOrigin(-g.size_m() / 2 + g.resolution_m() / 2, -g.size_m() / 2 + g.resolution_m() / 2, 0);
    gridImage_->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    updateRings(g.size_m());
    // Show more of what is ahead than behind, and no empty band past the map's far edge.
    viewHalfHeight_m_ = g.size_m() / 4 + 0.3;
    viewCentre_m_ = std::max(0.0, g.size_m() / 2 - viewHalfHeight_m_);
    vtkCamera* cam = renderer_->GetActiveCamera();
    cam->SetPosition(0, viewCentre_m_, 10);
    cam->SetFocalPoint(0, viewCentre_m_, 0);
    cam->SetParallelScale(viewHalfHeight_m_);
    placeRingLabels();
  }
  auto* dst = static_cast<unsigned char*>(gridImage_->GetScalarPointer());
  for (int j = 0; j < n; ++j) {
    const uchar* src = cells.ptr<uchar>(n - 1 - j);
    for (int i = 0; i < cells.cols; ++i, dst += 3) {
      const uchar c = src[i];
      if (c <= OccupancyGrid::Free + 40) {  // free: light floor colour
        dst[0] = 196; dst[1] = 206; dst[2] = 200;
      } else if (c >= OccupancyGrid::Occupied - 40) {  // occupied: strong red
        dst[0] = 210; dst[1] = 50; dst[2] = 50;
      } else {  // unknown: dark grey
        dst[0] = 66; dst[1] = 70; dst[2] = 80;
      }
    }
  }
  gridImage_->Modified();
  gridActor_->VisibilityOn();
}

void OccupancyView::updateContacts(const FrameResult& r) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  auto colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colours->SetNumberOfComponents(3);
  colours->SetName("colour");
  for (const auto& c : r.seg.contacts) {
    if (!c.hit) continue;
    const vtkIdType id = pts->InsertNextPoint(-c.point.y_m, c.point.x_m, 0.04);
    verts->InsertNextCell(1, &id);
    const QColor q = rangeColour(c.range_m(), far_m_);
    const unsigned char rgb[3] = {static_cast<unsigned char>(q.red()), static_cast<unsigned char>(q.green()),
                                  static_cast<unsigned char>(q.blue())};
    colours->InsertNextTypedTuple(rgb);
  }
  contacts_->SetPoints(pts);
  contacts_->SetVerts(verts);
  contacts_->GetPointData()->SetScalars(colours);
  contacts_->Modified();
}

void OccupancyView::updateWalls(const FrameResult& r) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  wallCount_ = 0;
  for (const WallLine& l : r.seg.lines) {
    if (!l.onFloor || !std::isfinite(l.floorA.x_m + l.floorA.y_m + l.floorB.x_m + l.floorB.y_m)) continue;
    const vtkIdType ids[2] = {pts->InsertNextPoint(-l.floorA.y_m, l.floorA.x_m, 0.035),
                              pts->InsertNextPoint(-l.floorB.y_m, l.floorB.x_m, 0.035)};
    lines->InsertNextCell(2, ids);
    ++wallCount_;
  }
  walls_->SetPoints(pts);
  walls_->SetLines(lines);
  walls_->Modified();
}

// Li et al.'s robot-camera mode: the nearest contact on the map (eqs 12-15).
void OccupancyView::updateMapReadout(const FrameResult& r) {
  const FloorContact* nearest = nullptr;
  for (const auto& c : r.seg.contacts)
    if (c.hit && (!nearest || c.range_m() < nearest->range_m())) nearest = &c;
  QString text;
  if (!r.frame.odomPose) {
    text = tr("map (eqs 12-15): no odometry");
  } else if (!nearest) {
    text = tr("map (eqs 12-15): no obstacle");
  } else {
    const Eigen::Vector2d m = mapPointFromOdometry(*r.frame.odomPose, nearest->point.x_m, nearest->point.y_m);
    text = tr("nearest obstacle on the map (eqs 12-15): X %1 m, Y %2 m").arg(m.x(), 0, 'f', 2).arg(m.y(), 0, 'f', 2);
  }
  mapReadout_->setText(text);
  mapReadout_->adjustSize();
  mapReadout_->setVisible(mapReadout_->width() + 8 <= vtk_->width());
}

void OccupancyView::showResult(const FrameResultPtr& r) {
  if (!r) return;
  updateMapReadout(*r);
  updateGrid(r->grid);
  updateContacts(*r);
  updateWalls(*r);
  vtk_->renderWindow()->Render();
  vtk_->update();
  ++rendered_;
}

}  // namespace sightline::gui
