#pragma once
// The method comparison figure (like the figures of Clarke, seed 003 ch. 9):
// the input frame, each enabled detector's evidence and the fused obstacle
// mask, side by side, each tile labelled. Drawn with QPainter into one QImage
// so that the on-screen view and the exported PNG are the same picture.
#include <string>
#include <vector>

#include <QImage>
#include <QRect>
#include <QSize>
#include <QString>
#include <QStringList>

#include "sightline/pipeline/frame_result.hpp"

namespace sightline::gui {

// Every detector of the registry (detectorRegistry(), declared once in core),
// then any other name found in the result's evidence list.
QStringList allDetectorIds(const FrameResult& r);
// Whether detector `id` ran on this frame: its enable parameter if the table
// has one, and its evidence is in the result.
bool detectorEnabled(const FrameResult& r, const QString& id);
// "Colour floor model (seed 003 (Clarke) ch. 5)": the registry's label and
// seed, or the bare name for a detector the registry does not know.
QString detectorTitle(const std::string& name);

struct ComparisonTile {
  QString label;  // "input", "colour  w 0.60", "fused mask" ...
  QImage image;
};
// input, then each enabled detector's evidence (in pipeline order), then the fused mask.
std::vector<ComparisonTile> comparisonTiles(const FrameResult& r);

struct ComparisonLayout {
  int columns = 0, rows = 0;
  QSize tile;              // image area of one tile
  QSize figure;            // the whole figure
  std::vector<QRect> images;  // where each tile's image goes
};
// Tiles of `frame`'s aspect at `tileWidth` px, at most 4 per row, with a header,
// a label bar above each tile and a colour-scale legend at the bottom.
ComparisonLayout comparisonLayout(int tiles, QSize frame, int tileWidth);
inline constexpr int kComparisonHeader = 28, kComparisonLabel = 22, kComparisonMargin = 8, kComparisonLegend = 30;

// The whole figure; a null image if the result has no frame. tileWidth <= 0
// means the frame's own width (full resolution, for export).
QImage renderComparisonFigure(const FrameResult& r, int tileWidth = 0);

}  // namespace sightline::gui
