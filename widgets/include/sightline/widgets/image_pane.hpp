#pragma once
// Base of the 2-D panes: paints one image letterboxed into the widget with a
// title, and lets a subclass draw overlays in image pixel coordinates.
#include <QImage>
#include <QString>
#include <QWidget>

class QPainter;

namespace sightline::gui {

class ImagePane : public QWidget {
  Q_OBJECT
 public:
  explicit ImagePane(const QString& title, QWidget* parent = nullptr);
  QString title() const { return title_; }
  const QImage& image() const { return image_; }
  // Where the image is drawn inside the widget (letterboxed, aspect kept).
  QRectF imageRect() const;
  QSize sizeHint() const override { return {480, 360}; }
  QSize minimumSizeHint() const override { return {200, 150}; }

 protected:
  void setImage(QImage img);
  void setPlaceholder(const QString& text);
  // Called with the painter already transformed so that (0,0)-(w,h) are image pixels.
  virtual void paintOverlay(QPainter& p);
  // Called untransformed, after the overlay, for legends and widget-space text.
  virtual void paintDecorations(QPainter& p);
  void paintEvent(QPaintEvent*) override;
  static constexpr int kTitleHeight = 20;

 private:
  QString title_, placeholder_;
  QImage image_;
};

}  // namespace sightline::gui
