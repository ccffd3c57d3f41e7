#include "sightline/widgets/comparison_figure.hpp"

#include <algorithm>
#include <cmath>

#include <QPainter>

#include "sightline/perception/detector_registry.hpp"
#include "sightline/widgets/image_convert.hpp"

namespace sightline::gui {
namespace {

const ParamSpec* specOf(const FrameResult& r, const std::string& key) {
  const ParamTable* t = r.params.table();
  return t ? t->find(key) : nullptr;
}

double paramOr(const FrameResult& r, const std::string& key, double fallback) {
  return specOf(r, key) ? r.params.get(key) : fallback;
}

const Evidence* evidenceOf(const FrameResult& r, const std::string& id) {
  for (const auto& [name, ev] : r.seg.evidence)
    if (name == id) return &ev;
  return nullptr;
}

}  // namespace

QStringList allDetectorIds(const FrameResult& r) {
  QStringList ids;
  for (const DetectorInfo& d : detectorRegistry()) ids << QString::fromStdString(d.name);
  for (const auto& [name, ev] : r.seg.evidence)
    if (!ids.contains(QString::fromStdString(name))) ids << QString::fromStdString(name);
  return ids;
}

bool detectorEnabled(const FrameResult& r, const QString& id) {
  const std::string name = id.toStdString();
  const DetectorInfo* d = findDetector(name);
  if (d && specOf(r, d->enableKey())) return r.params.getBool(d->enableKey()) && evidenceOf(r, name);
  return evidenceOf(r, name) != nullptr;
}

QString detectorTitle(const std::string& name) {
  const DetectorInfo* d = findDetector(name);
  if (!d) return QString::fromStdString(name);
  return QString::fromStdString(d->label) + QStringLiteral(" (") + QString::fromStdString(d->seed) + QStringLiteral(")");
}

std::vector<ComparisonTile> comparisonTiles(const FrameResult& r) {
  std::vector<ComparisonTile> tiles;
  const QImage input = matToQImage(r.frame.image);
  if (input.isNull()) return tiles;
  tiles.push_back({QObject::tr("input  ·  frame %1").arg(r.frame.seq), input});
  for (const auto& [name, ev] : r.seg.evidence) {
    if (ev.map.empty()) continue;
    // The registry names each detector's method and seed.
    QString label = detectorTitle(name);
    if (const DetectorInfo* d = findDetector(name); d && specOf(r, d->weightKey()))
      label += QObject::tr("  ·  w %1").arg(r.params.get(d->weightKey()), 0, 'f', 2);
    tiles.push_back({label, evidenceToQImage(ev.map)});
  }
  QString fused = QObject::tr("fused obstacle mask");
  if (specOf(r, "fusion.mode")) fused += "  ·  " + QString::fromStdString(r.params.getChoice("fusion.mode"));
  fused += QObject::tr("  ·  t %1").arg(paramOr(r, "fusion.threshold", 0.5), 0, 'f', 2);
  tiles.push_back({fused, maskOverlayQImage(r.frame.image, r.seg.obstacleMask)});
  return tiles;
}

ComparisonLayout comparisonLayout(int tiles, QSize frame, int tileWidth) {
  ComparisonLayout L;
  if (tiles <= 0 || frame.isEmpty()) return L;
  if (tileWidth <= 0) tileWidth = frame.width();
  // At most 4 per row; two balanced rows beyond that (7 tiles -> 4 + 3).
  L.columns = tiles <= 4 ? tiles : (tiles + 1) / 2;
  L.columns = std::min(L.columns, 4);
  L.rows = (tiles + L.columns - 1) / L.columns;
  L.tile = QSize(tileWidth, static_cast<int>(std::lround(static_cast<double>(tileWidth) * frame.height() / frame.width())));
  const int cellH = kComparisonLabel + L.tile.height();
  L.figure = QSize(L.columns * L.tile.width() + (L.columns + 1) * kComparisonMargin,
                   kComparisonHeader + L.rows * cellH + L.rows * kComparisonMargin + kComparisonLegend);
  for (int i = 0; i < tiles; ++i) {
    const int c = i % L.columns, row = i / L.columns;
    const int x = kComparisonMargin + c * (L.tile.width() + kComparisonMargin);
    const int y = kComparisonHeader + row * (cellH + kComparisonMargin) + kComparisonLabel;
    L.images.emplace_back(QPoint(x, y), L.tile);
  }
  return L;
}

QImage renderComparisonFigure(const FrameResult& r, int tileWidth) {
  const std::vector<ComparisonTile> tiles = comparisonTiles(r);
  if (tiles.empty()) return {};
  const QSize frame = tiles.front().image.size();
  const ComparisonLayout L = comparisonLayout(static_cast<int>(tiles.size()), frame, tileWidth);
  QImage fig(L.figure, QImage::Format_RGB32);
  fig.fill(QColor(24, 26, 30));
  QPainter p(&fig);
  p.setRenderHint(QPainter::Antialiasing);
  p.setRenderHint(QPainter::SmoothPixmapTransform);
  QFont f("Sans");
  f.setPixelSize(14);
  f.setBold(true);
  p.setFont(f);
  p.setPen(QColor(230, 232, 236));
  const int detectors = static_cast<int>(tiles.size()) - 2;
  p.drawText(QRect(kComparisonMargin, 0, L.figure.width() - 2 * kComparisonMargin, kComparisonHeader),
             Qt::AlignVCenter | Qt::AlignLeft,
             QObject::tr("Sightline — method comparison, %1 detector(s) on frame %2").arg(detectors).arg(r.frame.seq));
  f.setPixelSize(12);
  p.setFont(f);
  for (size_t i = 0; i < tiles.size(); ++i) {
    const QRect img = L.images[i];
    const QRect label(img.left(), img.top() - kComparisonLabel, img.width(), kComparisonLabel);
    p.fillRect(label, QColor(44, 48, 56));
    p.setPen(QColor(230, 232, 236));
    const QString text = QFontMetrics(f).elidedText(tiles[i].label, Qt::ElideRight, label.width() - 10);
    p.drawText(label.adjusted(6, 0, -4, 0), Qt::AlignVCenter | Qt::AlignLeft, text);
    p.drawImage(img, tiles[i].image);
  }
  // Colour scale of the evidence tiles.
  const int ly = L.figure.height() - kComparisonLegend + 8;
  const QRect bar(kComparisonMargin + 150, ly, std::min(240, L.figure.width() / 3), 12);
  p.setPen(QColor(200, 202, 208));
  p.drawText(QRect(kComparisonMargin, ly - 4, 145, 20), Qt::AlignVCenter | Qt::AlignLeft, QObject::tr("evidence  floor 0"));
  for (int i = 0; i < bar.width(); ++i)
    p.fillRect(QRect(bar.left() + i, bar.top(), 1, bar.height()), evidenceColour(static_cast<double>(i) / bar.width()));
  p.drawText(QRect(bar.right() + 8, ly - 4, L.figure.width() - bar.right() - 16, 20), Qt::AlignVCenter | Qt::AlignLeft,
             QObject::tr("1 obstacle        fused mask: red obstacle, green floor"));
  return fig;
}

}  // namespace sightline::gui
