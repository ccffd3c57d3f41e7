#include "sightline/widgets/plots_pane.hpp"

#include <QCheckBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QPainterPath>
#include <QPushButton>
#include <QSaveFile>
#include <QVBoxLayout>
#include <algorithm>
#include <cstdio>

#include "sightline/widgets/session.hpp"

namespace sightline::gui {

// ---- ring buffer -------------------------------------------------------------

PlotHistory::PlotHistory(double window_s, std::size_t maxRows) : window_s_(window_s), maxRows_(maxRows) {}

void PlotHistory::addFrame(const FrameResult& r) {
  PlotFrameRow row;
  row.t_s = r.processedAt_s;
  row.stages_ms = r.timings_ms;
  double nearest = kNoValue;
  for (const FloorContact& c : r.seg.contacts)
    if (c.hit && (std::isnan(nearest) || c.range_m() < nearest)) nearest = c.range_m();
  row.nearest_m = nearest;
  // The rate over the last 2 s of frames, as the status bar counts it.
  int n = 0;
  double first = row.t_s;
  for (auto it = frames_.rbegin(); it != frames_.rend() && row.t_s - it->t_s <= 2.0; ++it, ++n) first = it->t_s;
  if (n >= 1 && row.t_s > first) row.fps = n / (row.t_s - first);
  addFrame(std::move(row));
}

void PlotHistory::addFrame(PlotFrameRow row) {
  if (!std::isfinite(row.t_s)) return;
  const double t = row.t_s;
  frames_.push_back(std::move(row));
  trim(std::max(t, newest_s()));
}

void PlotHistory::addLink(const PlotLinkRow& row) {
  if (!std::isfinite(row.t_s)) return;
  links_.push_back(row);
  trim(std::max(row.t_s, newest_s()));
}

void PlotHistory::clear() {
  frames_.clear();
  links_.clear();
}

void PlotHistory::trim(double newest) {
  const double cut = newest - window_s_;
  while (!frames_.empty() && (frames_.front().t_s < cut || frames_.size() > maxRows_)) frames_.pop_front();
  while (!links_.empty() && (links_.front().t_s < cut || links_.size() > maxRows_)) links_.pop_front();
}

double PlotHistory::newest_s() const {
  double t = kNoValue;
  if (!frames_.empty()) t = frames_.back().t_s;
  if (!links_.empty()) t = std::isnan(t) ? links_.back().t_s : std::max(t, links_.back().t_s);
  return t;
}

double PlotHistory::oldest_s() const {
  double t = kNoValue;
  if (!frames_.empty()) t = frames_.front().t_s;
  if (!links_.empty()) t = std::isnan(t) ? links_.front().t_s : std::min(t, links_.front().t_s);
  return t;
}

std::vector<std::string> PlotHistory::stageNames() const {
  std::vector<std::string> names;
  for (const auto& f : frames_)
    for (const auto& [n, ms] : f.stages_ms)
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  return names;
}

std::vector<std::string> PlotHistory::csvColumns() const {
  std::vector<std::string> cols = {"t_s", "kind", "fps", "nearest_m"};
  for (std::string n : stageNames()) {
    std::replace(n.begin(), n.end(), ',', '_');
    cols.push_back(n + "_ms");
  }
  for (const char* c : {"v_cmd_mps", "v_meas_mps", "w_cmd_radps", "w_meas_radps", "battery_v", "link_age_ms"})
    cols.push_back(c);
  return cols;
}

namespace {
std::string cell(double v) {
  if (!std::isfinite(v)) return {};
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

std::string PlotHistory::csv() const {
  const std::vector<std::string> cols = csvColumns();
  const std::vector<std::string> stages = stageNames();
  std::string out;
  for (std::size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + cols[i];
  out += "\n";
  const double t0 = oldest_s();
  auto f = frames_.begin();
  auto l = links_.begin();
  char t[32];
  while (f != frames_.end() || l != links_.end()) {
    const bool takeFrame = l == links_.end() || (f != frames_.end() && f->t_s <= l->t_s);
    std::vector<std::string> row(cols.size());
    if (takeFrame) {
      std::snprintf(t, sizeof t, "%.3f", f->t_s - t0);
      row[0] = t;
      row[1] = "frame";
      row[2] = cell(f->fps);
      row[3] = cell(f->nearest_m);
      for (const auto& [n, ms] : f->stages_ms)
        row[4 + static_cast<std::size_t>(std::find(stages.begin(), stages.end(), n) - stages.begin())] = cell(ms);
      ++f;
    } else {
      std::snprintf(t, sizeof t, "%.3f", l->t_s - t0);
      row[0] = t;
      row[1] = "link";
      const std::size_t k = 4 + stages.size();
      row[k] = cell(l->commanded.v_mps);
      row[k + 1] = l->measured ? cell(l->measured->v_mps) : "";
      row[k + 2] = cell(l->commanded.w_radps);
      row[k + 3] = l->measured ? cell(l->measured->w_radps) : "";
      row[k + 4] = cell(l->battery_v);
      row[k + 5] = cell(l->linkAge_ms);
      ++l;
    }
    for (std::size_t i = 0; i < row.size(); ++i) out += (i ? "," : "") + row[i];
    out += "\n";
  }
  return out;
}

// ---- drawing -----------------------------------------------------------------

namespace {
struct Series {
  QString name;
  QColor colour;
  std::vector<QPointF> pts;  // (t_s, value); NaN values break the line
};
struct Strip {
  QString title;
  std::vector<Series> series;
  bool robust = false;  // y range ignores the top 2 % (start-up spikes); what lies above is clipped
};

const QColor kPalette[] = {{230, 230, 230}, {255, 160, 60}, {90, 180, 255},  {120, 220, 120},
                           {240, 100, 200}, {255, 230, 90}, {170, 130, 255}, {80, 220, 210}};

std::vector<Strip> buildStrips(const PlotHistory& h) {
  std::vector<Strip> strips;
  Strip stages{QObject::tr("stage time [ms]"), {}, true};
  // "total" and the five slowest stages (mean >= 0.5 ms, as the status bar lists them), in pipeline order.
  std::vector<std::pair<double, Series>> all;
  for (const std::string& name : h.stageNames()) {
    Series s{QString::fromStdString(name), {}, {}};
    double sum = 0;
    for (const auto& f : h.frames())
      for (const auto& [n, ms] : f.stages_ms)
        if (n == name) {
          s.pts.emplace_back(f.t_s, ms);
          sum += ms;
        }
    const double mean = s.pts.empty() ? 0 : sum / static_cast<double>(s.pts.size());
    all.emplace_back(name == "total" ? 1e9 : mean, std::move(s));
  }
  std::vector<double> means;
  for (const auto& [m, se] : all) means.push_back(m);
  std::sort(means.rbegin(), means.rend());
  const double cut = std::max(0.5, means.size() > 6 ? means[5] : 0.0);
  int colour = 1;
  for (auto& [m, se] : all) {
    if (m < cut) continue;
    se.colour = se.name == "total" ? kPalette[0] : kPalette[colour++ % 8];
    stages.series.push_back(std::move(se));
  }
  strips.push_back(std::move(stages));
  Series fps{QObject::tr("fps"), kPalette[2], {}}, nearest{QObject::tr("nearest"), kPalette[1], {}};
  for (const auto& f : h.frames()) {
    fps.pts.emplace_back(f.t_s, f.fps);
    nearest.pts.emplace_back(f.t_s, f.nearest_m);
  }
  strips.push_back({QObject::tr("frame rate [fps]"), {fps}});
  strips.push_back({QObject::tr("nearest obstacle [m]"), {nearest}});
  Series vc{QObject::tr("commanded"), kPalette[1], {}}, vm{QObject::tr("measured"), kPalette[2], {}};
  Series wc = vc, wm = vm, bat{QObject::tr("battery"), kPalette[3], {}}, age{QObject::tr("link age"), kPalette[4], {}};
  for (const auto& l : h.links()) {
    vc.pts.emplace_back(l.t_s, l.commanded.v_mps);
    vm.pts.emplace_back(l.t_s, l.measured ? l.measured->v_mps : kNoValue);
    wc.pts.emplace_back(l.t_s, l.commanded.w_radps);
    wm.pts.emplace_back(l.t_s, l.measured ? l.measured->w_radps : kNoValue);
    bat.pts.emplace_back(l.t_s, l.battery_v);
    age.pts.emplace_back(l.t_s, l.linkAge_ms);
  }
  strips.push_back({QObject::tr("v [m/s]"), {vc, vm}});
  strips.push_back({QObject::tr("ω [rad/s]"), {wc, wm}});
  strips.push_back({QObject::tr("battery [V]"), {bat}});
  strips.push_back({QObject::tr("link age [ms]"), {age}});
  return strips;
}

// The series as polylines clipped to the plot; NaN values and gaps of more than a second break them.
template <typename MapX, typename MapY>
void drawSeries(QPainter& p, const QRectF& plot, const std::vector<Series>& series, MapX X, MapY Y) {
  p.save();
  p.setClipRect(plot);
  for (const auto& se : series) {
    QPainterPath path;
    bool pen = false;
    double prevT = -1e18;
    for (const QPointF& q : se.pts) {
      if (q.x() - prevT > 1.0) pen = false;  // a gap of more than a second is not bridged
      prevT = q.x();
      if (!std::isfinite(q.y())) {
        pen = false;
        continue;
      }
      const QPointF at(X(q.x()), Y(q.y()));
      if (pen)
        path.lineTo(at);
      else
        path.moveTo(at);
      pen = true;
    }
    p.setPen(QPen(se.colour, 1.4));
    p.drawPath(path);
  }
  p.restore();
}

// One strip: title, y range from its data (or 0..1 when empty), three grid
// lines with labels, the series, and a legend when there is more than one.
void drawStrip(QPainter& p, const QRectF& r, const Strip& s, double t0, double t1, bool timeLabels) {
  const QFontMetricsF fm(p.font());
  const double labelW = fm.horizontalAdvance("-0000.0") + 6;
  double legendW = 0;
  if (s.series.size() > 1)
    for (const auto& se : s.series) legendW += fm.horizontalAdvance(se.name) + 18;
  // The legend sits beside the title when it fits, else on a line of its own.
  const bool legendLine = legendW > r.width() - labelW - fm.horizontalAdvance(s.title) - 30;
  const double head = fm.height() * (legendLine ? 2 : 1) + 2;
  const QRectF plot(r.left() + labelW, r.top() + head, r.width() - labelW - 6,
                    r.height() - head - 2 - (timeLabels ? fm.height() + 2 : 0));
  std::vector<double> ys;
  for (const auto& se : s.series)
    for (const QPointF& q : se.pts)
      if (std::isfinite(q.y())) ys.push_back(q.y());
  double lo = 0, hi = 1;
  if (!ys.empty()) {
    std::sort(ys.begin(), ys.end());
    lo = ys.front();
    hi = s.robust ? ys[static_cast<std::size_t>(0.98 * static_cast<double>(ys.size() - 1))] : ys.back();
  }
  if (hi - lo < 1e-9) lo -= 0.5, hi += 0.5;
  const double pad = 0.08 * (hi - lo);
  lo -= pad;
  hi += pad;
  auto X = [&](double t) { return plot.left() + (t - t0) / (t1 - t0) * plot.width(); };
  auto Y = [&](double v) { return plot.bottom() - (v - lo) / (hi - lo) * plot.height(); };
  p.setPen(QColor(200, 200, 200));
  p.drawText(QRectF(r.left() + labelW, r.top(), r.width(), fm.height()), Qt::AlignLeft | Qt::AlignVCenter, s.title);
  p.fillRect(plot, QColor(28, 28, 30));
  p.setPen(QPen(QColor(70, 70, 74), 1, Qt::DotLine));
  for (int i = 0; i <= 2; ++i) {
    const double v = lo + (hi - lo) * (0.1 + 0.4 * i);
    p.drawLine(QPointF(plot.left(), Y(v)), QPointF(plot.right(), Y(v)));
    p.save();
    p.setPen(QColor(170, 170, 170));
    p.drawText(QRectF(r.left(), Y(v) - fm.height() / 2, labelW - 4, fm.height()), Qt::AlignRight | Qt::AlignVCenter,
               QString::number(v, 'f',
                               std::abs(hi - lo) < 2    ? 2
                               : std::abs(hi - lo) < 20 ? 1
                                                        : 0));
    p.restore();
  }
  for (double t = 0; t >= t0 - t1; t -= 10) {  // a tick every 10 s back from now
    p.drawLine(QPointF(X(t1 + t), plot.top()), QPointF(X(t1 + t), plot.bottom()));
    if (timeLabels) {
      p.save();
      p.setPen(QColor(170, 170, 170));
      const bool first = t - 10 < t0 - t1, last = t == 0;  // the edge labels stay inside the pane
      const QRectF box = last ? QRectF(X(t1) - 60, plot.bottom() + 1, 60, fm.height())
                         : first ? QRectF(X(t1 + t), plot.bottom() + 1, 60, fm.height())
                                 : QRectF(X(t1 + t) - 30, plot.bottom() + 1, 60, fm.height());
      p.drawText(box, (last ? Qt::AlignRight : first ? Qt::AlignLeft : Qt::AlignHCenter) | Qt::AlignVCenter,
                 last ? QObject::tr("now") : QObject::tr("%1 s").arg(t, 0, 'f', 0));
      p.restore();
    }
  }
  drawSeries(p, plot, s.series, X, Y);
  if (s.series.size() > 1) {
    const double ly = legendLine ? r.top() + fm.height() : r.top();
    double x = plot.right() - 4;
    for (auto it = s.series.rbegin(); it != s.series.rend(); ++it) {
      const double w = fm.horizontalAdvance(it->name) + 18;
      x -= w;
      p.fillRect(QRectF(x, ly + fm.height() / 2 - 1, 10, 3), it->colour);
      p.setPen(it->colour);
      p.drawText(QRectF(x + 13, ly, w, fm.height()), Qt::AlignLeft | Qt::AlignVCenter, it->name);
    }
  }
}
}  // namespace

void PlotsPane::paintPlots(QPainter& p, const QRectF& area) const {
  p.fillRect(area, QColor(18, 18, 20));
  p.setRenderHint(QPainter::Antialiasing);
  const double t1 = std::isnan(history_.newest_s()) ? 0.0 : history_.newest_s();
  const double t0 = t1 - history_.window_s();
  const std::vector<Strip> strips = buildStrips(history_);
  const double h = area.height() / static_cast<double>(strips.size());
  for (std::size_t i = 0; i < strips.size(); ++i)
    drawStrip(p, QRectF(area.left(), area.top() + h * static_cast<double>(i), area.width(), h), strips[i], t0, t1,
              i + 1 == strips.size());
  if (paused_) {
    p.setPen(QColor(255, 200, 80));
    p.drawText(area.adjusted(0, 2, -8, 0), Qt::AlignRight | Qt::AlignTop, tr("PAUSED"));
  }
}

// ---- the pane -----------------------------------------------------------------

class PlotCanvas : public QWidget {
 public:
  explicit PlotCanvas(const PlotsPane* pane) : pane_(pane) { setMinimumSize(260, 420); }

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter p(this);
    pane_->paintPlots(p, rect());
  }

 private:
  const PlotsPane* pane_;
};

PlotsPane::PlotsPane(QWidget* parent) : QWidget(parent), exportDir_(QDir::currentPath()) {
  setObjectName("plots");
  auto* lay = new QVBoxLayout(this);
  lay->setContentsMargins(2, 2, 2, 2);
  auto* bar = new QHBoxLayout;
  pause_ = new QPushButton(tr("Pause"));
  pause_->setObjectName("plots.pause");
  pause_->setCheckable(true);
  pause_->setToolTip(tr("Freeze the plots: new samples are ignored until resumed, so an export shows what you see"));
  auto* csv = new QPushButton(tr("CSV…"));
  csv->setObjectName("plots.csv");
  csv->setToolTip(tr("Export the last 60 s as CSV (one row per frame or link sample)"));
  auto* png = new QPushButton(tr("PNG…"));
  png->setObjectName("plots.png");
  png->setToolTip(tr("Export the plots as PNG at 2×"));
  for (auto* b : {pause_, csv, png}) b->setFocusPolicy(Qt::NoFocus);
  bar->addWidget(new QLabel(tr("last 60 s")));
  bar->addStretch(1);
  bar->addWidget(pause_);
  bar->addWidget(csv);
  bar->addWidget(png);
  lay->addLayout(bar);
  canvas_ = new PlotCanvas(this);
  lay->addWidget(canvas_, 1);
  connect(pause_, &QPushButton::toggled, this, &PlotsPane::setPaused);
  auto exportTo = [this](const QString& filter, const QString& suffix, auto save) {
    const QString p =
        QFileDialog::getSaveFileName(this, tr("Export plots"), QDir(exportDir_).filePath("plots." + suffix), filter);
    if (p.isEmpty()) return;
    const QString err = save(p);
    emit message(err.isEmpty() ? tr("plots exported: %1").arg(p) : tr("plots not exported: %1").arg(err));
    if (err.isEmpty()) emit exported(p);
  };
  connect(csv, &QPushButton::clicked, this,
          [this, exportTo] { exportTo(tr("CSV (*.csv)"), "csv", [this](const QString& p) { return saveCsv(p); }); });
  connect(png, &QPushButton::clicked, this,
          [this, exportTo] { exportTo(tr("PNG (*.png)"), "png", [this](const QString& p) { return savePng(p); }); });
  repaint_.setInterval(200);  // 5 Hz is smooth for a 60 s window and cheap
  connect(&repaint_, &QTimer::timeout, this, [this] {
    if (dirty_ && isVisible()) canvas_->update();
    dirty_ = false;
  });
  repaint_.start();
}

void PlotsPane::attach(Session& session) {
  sample_.setInterval(100);
  connect(&sample_, &QTimer::timeout, this, [this, &session] {
    const session::SessionStatus st = session.status();
    PlotLinkRow row;
    row.t_s = monotonicSeconds();
    row.commanded = session.control().lastOutput().command;
    if (auto l = session.link()) {
      if (auto o = l->latestOdometry()) row.measured = o->twist;
      const RobotStatus s = l->status();
      if (s.battery_v > 0) row.battery_v = s.battery_v;
      if (s.lastPacketAge_s >= 0) row.linkAge_ms = s.lastPacketAge_s * 1e3;
    }
    addLinkSample(row);
  });
  sample_.start();
}

void PlotsPane::addResult(const FrameResultPtr& r) {
  if (!r || paused_) return;
  history_.addFrame(*r);
  dirty_ = true;
}

void PlotsPane::addLinkSample(const PlotLinkRow& row) {
  if (paused_) return;
  history_.addLink(row);
  dirty_ = true;
}

void PlotsPane::setPaused(bool on) {
  paused_ = on;
  if (pause_->isChecked() != on) pause_->setChecked(on);
  pause_->setText(on ? tr("Resume") : tr("Pause"));
  canvas_->update();
}

QImage PlotsPane::render(QSize logical, double scale) const {
  QImage img(logical * scale, QImage::Format_ARGB32_Premultiplied);
  img.setDevicePixelRatio(scale);
  img.fill(Qt::black);
  QPainter p(&img);
  p.setFont(font());
  paintPlots(p, QRectF(QPointF(0, 0), QSizeF(logical)));
  return img;
}

QString PlotsPane::saveCsv(const QString& path) const {
  QSaveFile f(path);
  if (!QFileInfo(path).absoluteDir().exists())
    return tr("folder does not exist: %1").arg(QFileInfo(path).absolutePath());
  if (!f.open(QIODevice::WriteOnly)) return tr("cannot write %1: %2").arg(path, f.errorString());
  f.write(QByteArray::fromStdString(history_.csv()));
  if (!f.commit()) return tr("cannot write %1: %2").arg(path, f.errorString());
  return {};
}

QString PlotsPane::savePng(const QString& path, double scale) const {
  if (!QFileInfo(path).absoluteDir().exists())
    return tr("folder does not exist: %1").arg(QFileInfo(path).absolutePath());
  const QSize size = canvas_->size().width() > 100 ? canvas_->size() : QSize(640, 720);
  if (!render(size, scale).save(path, "PNG")) return tr("cannot write %1").arg(path);
  return {};
}

}  // namespace sightline::gui
