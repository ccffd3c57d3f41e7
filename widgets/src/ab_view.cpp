#include "sightline/widgets/ab_view.hpp"

#include <algorithm>

#include <QFileDialog>
#include <QFileInfo>
#include <QPainter>
#include <QTime>
#include <QToolButton>

#include "sightline/pipeline/pipeline.hpp"
#include "sightline/widgets/image_convert.hpp"

namespace sightline::gui {
namespace {

QString describe(const char* side, const QString& name, const AbSummary& s) {
  return QString("%1: %2 — obstacle %3 %, nearest %4")
      .arg(side, name)
      .arg(100.0 * s.obstacleFraction, 0, 'f', 1)
      .arg(s.nearest_m >= 0 ? QString::number(s.nearest_m, 'f', 2) + " m" : QString("none"));
}

// The camera image dimmed to grey; magenta where only A calls obstacle, cyan where only B does.
QImage differenceImage(const cv::Mat& bgr, const cv::Mat1b& a, const cv::Mat1b& b) {
  QImage base = matToQImage(bgr).convertToFormat(QImage::Format_RGB32);
  if (base.isNull() || a.size() != b.size() || a.cols != base.width() || a.rows != base.height()) return base;
  for (int y = 0; y < base.height(); ++y) {
    auto* row = reinterpret_cast<QRgb*>(base.scanLine(y));
    for (int x = 0; x < base.width(); ++x) {
      const bool oa = a(y, x) != 0, ob = b(y, x) != 0;
      const int g = qGray(row[x]) / 3;
      row[x] = oa == ob ? qRgb(g, g, g) : oa ? qRgb(235, 60, 200) : qRgb(40, 210, 235);
    }
  }
  return base;
}

}  // namespace

AbSummary summarize(const FrameResult& r) {
  AbSummary s;
  const cv::Mat1b& m = r.seg.obstacleMask;
  if (!m.empty()) s.obstacleFraction = static_cast<double>(cv::countNonZero(m)) / static_cast<double>(m.total());
  for (const FloorContact& c : r.seg.contacts)
    if (c.hit && (s.nearest_m < 0 || c.range_m() < s.nearest_m)) s.nearest_m = c.range_m();
  return s;
}

double maskDifference(const cv::Mat1b& a, const cv::Mat1b& b) {
  if (a.empty() || a.size() != b.size()) return 0;
  cv::Mat1b differ = (a != 0) != (b != 0);
  return static_cast<double>(cv::countNonZero(differ)) / static_cast<double>(a.total());
}

AbView::AbView(const CameraModel& camera, const ParamValues& initialB, QWidget* parent)
    : ImagePane(tr("A/B"), parent), nameB_(tr("start-up values")),
      paramsB_(initialB), camera_(camera) {
  setObjectName("abView");
  load_ = new QToolButton(this);
  load_->setObjectName("abLoadPresetB");
  load_->setText(tr("B: load preset…"));
  load_->setToolTip(tr("Run side B with the values of a preset file"));
  copy_ = new QToolButton(this);
  copy_->setObjectName("abCopySliders");
  copy_->setText(tr("B = sliders"));
  copy_->setToolTip(tr("Side B takes the current sliders; then change the sliders to compare against them"));
  for (QToolButton* b : {load_, copy_}) {
    b->setFocusPolicy(Qt::NoFocus);
    b->setAutoRaise(true);
    b->setStyleSheet("QToolButton{color:#e6e8ec;padding:0 8px;}");
  }
  connect(copy_, &QToolButton::clicked, this, &AbView::copySlidersToB);
  connect(load_, &QToolButton::clicked, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Preset for side B"), {}, tr("Presets (*.json);;All files (*)"));
    if (!path.isEmpty()) loadPresetB(path);
  });
  setPlaceholder(tr("waiting for frames…"));
  thread_ = std::thread([this] { run(); });
}

AbView::~AbView() {
  {
    std::lock_guard lk(m_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

QString AbView::loadPresetB(const QString& path) {
  ParamValues next = paramsB();
  if (const std::string err = next.loadPreset(path.toStdString()); !err.empty()) {
    const QString msg = tr("preset B not loaded: %1").arg(QString::fromStdString(err));
    emit message(msg);
    return msg;
  }
  setParamsB(next, QFileInfo(path).fileName());
  emit message(tr("A/B: side B runs %1").arg(path));
  return {};
}

void AbView::setParamsB(const ParamValues& values, const QString& name) {
  {
    std::lock_guard lk(m_);
    paramsB_ = values;
  }
  nameB_ = name;
  submit();
}

ParamValues AbView::paramsB() const {
  std::lock_guard lk(m_);
  return paramsB_;
}

void AbView::copySlidersToB() {
  if (latestA_) setParamsB(latestA_->params, tr("sliders at %1").arg(QTime::currentTime().toString("HH:mm:ss")));
}

void AbView::showResult(const FrameResultPtr& r) {
  if (!r) return;
  latestA_ = r;
  if (isVisible()) submit();
}

void AbView::submit() {
  if (!latestA_) return;
  {
    std::lock_guard lk(m_);
    job_ = std::make_pair(latestA_, paramsB_);  // an older job not yet started is dropped
  }
  cv_.notify_one();
}

void AbView::run() {
  Pipeline pipeline(camera_);
  std::uint64_t lastSeq = ~0ull;
  for (;;) {
    std::pair<FrameResultPtr, ParamValues> job;
    {
      std::unique_lock lk(m_);
      cv_.wait(lk, [this] { return stop_ || job_; });
      if (stop_) return;
      job = std::move(*job_);
      job_.reset();
    }
    // The two-frame detectors need the frame before; anything else starts afresh.
    if (job.first->frame.seq != lastSeq + 1) pipeline.reset();
    lastSeq = job.first->frame.seq;
    std::string error;
    FrameResultPtr b;
    try {
      b = pipeline.process(job.first->frame, job.second, &error);
    } catch (const std::exception& e) {
      error = e.what();
    }
    QMetaObject::invokeMethod(
        this, [this, a = job.first, b, e = QString::fromStdString(error)] { finished(a, b, e); }, Qt::QueuedConnection);
  }
}

void AbView::finished(const FrameResultPtr& a, const FrameResultPtr& b, const QString& error) {
  shownA_ = a;
  shownB_ = b;
  errorB_ = b ? QString() : (error.isEmpty() ? tr("no result") : error);
  const AbSummary sa = summarize(*a);
  captionA_ = describe("A", tr("current sliders"), sa);
  if (b) {
    captionB_ = describe("B", nameB_, summarize(*b));
    captionDiff_ = tr("A and B differ on %1 % of the pixels")
                       .arg(100.0 * maskDifference(a->seg.obstacleMask, b->seg.obstacleMask), 0, 'f', 1);
  } else {
    captionB_ = tr("B: %1 — %2").arg(nameB_, errorB_);
    captionDiff_.clear();
  }
  rebuild();
  emit compared(a->frame.seq);
}

void AbView::resizeEvent(QResizeEvent* e) {
  ImagePane::resizeEvent(e);
  const int wc = copy_->sizeHint().width(), wl = load_->sizeHint().width();
  copy_->setGeometry(width() - wc - 2, 0, wc, kTitleHeight);
  load_->setGeometry(width() - wc - wl - 4, 0, wl, kTitleHeight);
  rebuild();
}

void AbView::showEvent(QShowEvent* e) {
  ImagePane::showEvent(e);
  submit();
}

void AbView::rebuild() {
  if (!shownA_ || shownA_->frame.image.empty()) return;
  const cv::Mat& img = shownA_->frame.image;
  // A 2x2 grid at the pane's size (text stays 1:1): A | B over difference | legend,
  // a caption under each image.
  const int gap = 6, captionH = 34;
  const double aspect = static_cast<double>(img.cols) / std::max(1, img.rows);
  const int availW = std::max(320, width()), availH = std::max(240, height() - kTitleHeight);
  const int byW = (availW - gap) / 2;
  const int byH = static_cast<int>(((availH - gap) / 2.0 - captionH) * aspect);
  const int tw = std::max(120, std::min(byW, byH));
  const int th = static_cast<int>(tw / aspect), cellH = th + captionH;
  QImage fig(2 * tw + gap, 2 * cellH + gap, QImage::Format_RGB32);
  fig.fill(QColor(28, 30, 35));
  QPainter p(&fig);
  p.setRenderHint(QPainter::SmoothPixmapTransform);
  const QImage tiles[3] = {
      maskOverlayQImage(img, shownA_->seg.obstacleMask),
      shownB_ ? maskOverlayQImage(img, shownB_->seg.obstacleMask) : matToQImage(img),
      shownB_ ? differenceImage(img, shownA_->seg.obstacleMask, shownB_->seg.obstacleMask) : QImage()};
  const QString captions[3] = {captionA_, captionB_, captionDiff_};
  QFont f = p.font();
  f.setPixelSize(12);
  p.setFont(f);
  for (int i = 0; i < 3; ++i) {
    const QRect tile((i % 2) * (tw + gap), (i / 2) * (cellH + gap), tw, th);
    if (!tiles[i].isNull()) p.drawImage(tile, tiles[i]);
    p.setPen(QColor(225, 228, 232));
    p.drawText(QRect(tile.x() + 2, tile.bottom() + 3, tw - 4, captionH - 4), Qt::AlignLeft | Qt::AlignTop | Qt::TextWordWrap,
               captions[i]);
  }
  // The legend cell.
  const QRect legend(tw + gap + 8, cellH + gap + 8, tw - 16, cellH - 16);
  const std::pair<QColor, QString> keys[] = {{QColor(200, 60, 60), tr("obstacle (A, B)")},
                                             {QColor(60, 170, 80), tr("floor (A, B)")},
                                             {QColor(235, 60, 200), tr("obstacle in A only")},
                                             {QColor(40, 210, 235), tr("obstacle in B only")}};
  int y = legend.top();
  for (const auto& [colour, text] : keys) {
    p.fillRect(QRect(legend.left(), y + 2, 12, 12), colour);
    p.drawText(QRect(legend.left() + 18, y, legend.width() - 18, 16), Qt::AlignLeft | Qt::AlignVCenter, text);
    y += 18;
  }
  p.setPen(QColor(160, 165, 172));
  p.drawText(QRect(legend.left(), y + 4, legend.width(), legend.bottom() - y - 4), Qt::AlignLeft | Qt::AlignTop | Qt::TextWordWrap,
             tr("A: what the session runs (the sliders). B: a second pipeline on the same frames, "
                "newest first; \"B: load preset…\" or \"B = sliders\" above."));
  p.end();
  setImage(fig);
}

}  // namespace sightline::gui
