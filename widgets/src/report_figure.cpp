#include "sightline/widgets/report_figure.hpp"

#include <QClipboard>
#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QGuiApplication>
#include <QPageSize>
#include <QPainter>
#include <QPdfWriter>
#include <QWidget>
#include <algorithm>
#include <cmath>

#include "sightline/widgets/screenshot.hpp"

namespace sightline::gui {

namespace {
constexpr double kMargin = 16, kPaneW = 640, kCaptionH = 22, kHeaderH = 64, kLineH = 17, kGap = 10;

QString valueText(const ParamSpec& s, double v) {
  switch (s.type) {
    case ParamType::Bool:
      return v != 0 ? "on" : "off";
    case ParamType::Int:
      return QString::number(static_cast<long long>(std::lround(v)));
    case ParamType::Choice: {
      const auto i = static_cast<std::size_t>(std::lround(v));
      return i < s.choices.size() ? QString::fromStdString(s.choices[i]) : QString::number(v);
    }
    case ParamType::Double:
      break;
  }
  return QString::number(v, 'g', 4);
}

// Each pane keeps its aspect ratio inside a kPaneW-wide cell; a row is as tall as its tallest pane.
double paneHeight(const QImage& img) {
  if (img.isNull() || img.width() == 0) return kPaneW * 0.6;
  return kPaneW * static_cast<double>(img.height()) / img.width();
}
double rowHeight(const ReportFigureInput& in, int row) {
  double h = 0;
  for (int i = row * 2; i < std::min(row * 2 + 2, static_cast<int>(in.panes.size())); ++i)
    h = std::max(h, paneHeight(in.panes[i].second));
  return h + kCaptionH;
}
int paramRows(const ReportFigureInput& in) { return std::max(1, static_cast<int>((in.changedParams.size() + 1) / 2)); }
}  // namespace

QStringList changedParameters(const ParamValues& current) {
  QStringList out;
  if (!current.table()) return out;
  for (const ParamSpec& s : current.table()->specs()) {
    const auto it = current.values().find(s.key);
    if (it == current.values().end() || it->second == s.def) continue;
    const QString unit = s.unit.empty() ? QString() : " " + QString::fromStdString(s.unit);
    out << QStringLiteral("%1 = %2%3 (default %4)")
               .arg(QString::fromStdString(s.key), valueText(s, it->second), unit, valueText(s, s.def));
  }
  return out;
}

ReportFigureInput collectReportInput(const QList<QPair<QString, QWidget*>>& panes, const ParamValues& params,
                                     const QString& source) {
  ReportFigureInput in;
  in.source = source;
  in.version = QCoreApplication::applicationVersion();
  if (in.version.isEmpty()) in.version = QStringLiteral(SIGHTLINE_WIDGETS_VERSION);
  in.when = QDateTime::currentDateTime();
  for (const auto& [caption, w] : panes) in.panes.append({caption, grabWidget(w, kScreenshotScale).toImage()});
  in.changedParams = changedParameters(params);
  return in;
}

QSizeF reportPageSize(const ReportFigureInput& in) {
  const int rows = (static_cast<int>(in.panes.size()) + 1) / 2;
  double h = kMargin + kHeaderH;
  for (int r = 0; r < rows; ++r) h += rowHeight(in, r) + kGap;
  h += kLineH * (paramRows(in) + 1) + kMargin;
  return {kMargin * 2 + kPaneW * 2 + kGap, h};
}

void paintReport(QPainter& p, const ReportFigureInput& in) {
  const QSizeF page = reportPageSize(in);
  p.fillRect(QRectF(QPointF(0, 0), page), Qt::white);
  p.setRenderHint(QPainter::Antialiasing);
  p.setRenderHint(QPainter::SmoothPixmapTransform);
  QFont title = p.font();
  title.setPixelSize(20);
  title.setBold(true);
  QFont body = p.font();
  body.setPixelSize(13);
  const double w = page.width() - 2 * kMargin;
  p.setPen(Qt::black);
  p.setFont(title);
  p.drawText(QRectF(kMargin, kMargin, w, 26), Qt::AlignLeft | Qt::AlignVCenter,
             QObject::tr("Sightline — %1").arg(in.source));
  p.setFont(body);
  p.setPen(QColor(70, 70, 70));
  p.drawText(QRectF(kMargin, kMargin + 28, w, 18), Qt::AlignLeft | Qt::AlignVCenter,
             QObject::tr("%1   ·   Sightline %2").arg(in.when.toString("yyyy-MM-dd HH:mm:ss t"), in.version));
  double y = kMargin + kHeaderH;
  const int rows = (static_cast<int>(in.panes.size()) + 1) / 2;
  for (int r = 0; r < rows; ++r) {
    const double rh = rowHeight(in, r);
    for (int c = 0; c < 2 && r * 2 + c < static_cast<int>(in.panes.size()); ++c) {
      const auto& [caption, img] = in.panes[r * 2 + c];
      const double x = kMargin + c * (kPaneW + kGap);
      p.setPen(Qt::black);
      p.drawText(QRectF(x, y, kPaneW, kCaptionH), Qt::AlignLeft | Qt::AlignVCenter, caption);
      const QRectF target(x, y + kCaptionH, kPaneW, paneHeight(img));
      if (img.isNull()) {
        p.setPen(QColor(160, 160, 160));
        p.drawRect(target);
        p.drawText(target, Qt::AlignCenter, QObject::tr("(not available)"));
      } else {
        p.drawImage(target, img);
      }
    }
    y += rh + kGap;
  }
  p.setPen(Qt::black);
  QFont bold = body;
  bold.setBold(true);
  p.setFont(bold);
  p.drawText(QRectF(kMargin, y, w, kLineH), Qt::AlignLeft | Qt::AlignVCenter,
             in.changedParams.isEmpty()
                 ? QObject::tr("All parameters at their defaults")
                 : QObject::tr("Parameters that differ from the defaults (%1)").arg(in.changedParams.size()));
  p.setFont(body);
  p.setPen(QColor(30, 30, 30));
  const int half = paramRows(in);
  for (int i = 0; i < in.changedParams.size(); ++i) {
    const double x = kMargin + (i < half ? 0 : kPaneW + kGap);
    const double ly = y + kLineH * (1 + (i < half ? i : i - half));
    p.drawText(QRectF(x, ly, kPaneW, kLineH), Qt::AlignLeft | Qt::AlignVCenter,
               p.fontMetrics().elidedText(in.changedParams[i], Qt::ElideRight, static_cast<int>(kPaneW)));
  }
}

QImage renderReportFigure(const ReportFigureInput& in, double scale) {
  const QSizeF page = reportPageSize(in);
  QImage img((page * scale).toSize(), QImage::Format_RGB32);
  img.setDevicePixelRatio(scale);
  img.fill(Qt::white);
  QPainter p(&img);
  paintReport(p, in);
  return img;
}

QString saveReportFigure(const ReportFigureInput& in, const QString& pngPath, QString* pdfPath, bool clipboard) {
  const QFileInfo fi(pngPath);
  if (!fi.absoluteDir().exists()) return QObject::tr("folder does not exist: %1").arg(fi.absolutePath());
  const QImage img = renderReportFigure(in, kScreenshotScale);
  if (!img.save(pngPath, "PNG")) return QObject::tr("could not write %1").arg(pngPath);
  const QString pdf = fi.absoluteDir().filePath(fi.completeBaseName() + ".pdf");
  {
    QPdfWriter writer(pdf);
    const QSizeF page = reportPageSize(in);
    writer.setPageSize(QPageSize(page, QPageSize::Point, QString(), QPageSize::ExactMatch));
    writer.setPageMargins(QMarginsF(0, 0, 0, 0));
    writer.setResolution(144);  // 2 device units per point: the panes keep their 2× pixels
    writer.setCreator(QStringLiteral("Sightline %1").arg(in.version));
    writer.setTitle(QObject::tr("Sightline — %1").arg(in.source));
    QPainter p;
    if (!p.begin(&writer)) return QObject::tr("could not write %1").arg(pdf);
    p.scale(writer.width() / page.width(), writer.height() / page.height());
    paintReport(p, in);
    p.end();
  }
  if (!QFileInfo(pdf).isFile() || QFileInfo(pdf).size() == 0) return QObject::tr("could not write %1").arg(pdf);
  if (pdfPath) *pdfPath = pdf;
  if (clipboard)
    if (QClipboard* cb = QGuiApplication::clipboard()) cb->setImage(img);
  return {};
}

}  // namespace sightline::gui
