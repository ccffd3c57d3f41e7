#pragma once
// The report figure (issue 11): the four panes in a 2×2 grid, grabbed at 2×,
// under a header naming the source / scenario, the time and the version, and
// over the list of parameters that differ from their defaults — one PNG, the
// same page as a PDF (vector text, the panes as images), and a copy on the
// clipboard, ready to paste into a report.
#include <QDateTime>
#include <QImage>
#include <QList>
#include <QPair>
#include <QString>
#include <QStringList>

#include "sightline/common/params.hpp"

class QPainter;
class QWidget;

namespace sightline::gui {

struct ReportFigureInput {
  QString source;   // the source / scenario description
  QString version;  // Sightline's version
  QDateTime when;
  QList<QPair<QString, QImage>> panes;  // caption, grab (any device pixel ratio)
  QStringList changedParams;            // one line per parameter that differs from its default
};

// "key = value unit (default d)" for every parameter of `current` whose value
// differs from its declared default, in table order; choices by name.
QStringList changedParameters(const ParamValues& current);

// Grabs each pane at 2× and fills in the rest; version from the application
// (or the build when the application sets none).
ReportFigureInput collectReportInput(const QList<QPair<QString, QWidget*>>& panes, const ParamValues& params,
                                     const QString& source);

// The page's logical size (points / logical pixels) for this input.
QSizeF reportPageSize(const ReportFigureInput& in);
void paintReport(QPainter& p, const ReportFigureInput& in);
// At `scale` device pixels per logical pixel (2 = "2×").
QImage renderReportFigure(const ReportFigureInput& in, double scale = 2.0);

// Writes `pngPath` and the same page as PDF next to it (same name, .pdf), and
// copies the PNG image to the clipboard when `clipboard`. Returns an error
// message naming what failed, or empty; `pdfPath` receives the PDF's path.
QString saveReportFigure(const ReportFigureInput& in, const QString& pngPath, QString* pdfPath = nullptr,
                         bool clipboard = true);

}  // namespace sightline::gui
