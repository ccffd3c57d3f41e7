#include "sightline/widgets/banner.hpp"

#include <QHBoxLayout>
#include <QLabel>
#include <QMainWindow>
#include <QToolBar>
#include <QToolButton>

namespace sightline::gui {

Banner::Banner(QWidget* parent) : QFrame(parent) {
  setObjectName("banner");
  auto* row = new QHBoxLayout(this);
  row->setContentsMargins(10, 4, 4, 4);
  label_ = new QLabel;
  label_->setObjectName("bannerText");
  label_->setWordWrap(false);  // word wrap in a tool bar makes it tall; the tool tip has all of it
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Maximum);
  label_->setTextInteractionFlags(Qt::TextSelectableByMouse);  // a path or an error can be copied
  row->addWidget(label_, 1);
  close_ = new QToolButton;
  close_->setObjectName("bannerClose");
  close_->setText(QStringLiteral("✕"));
  close_->setToolTip(tr("Dismiss"));
  close_->setAutoRaise(true);
  close_->setFocusPolicy(Qt::NoFocus);
  row->addWidget(close_);
  connect(close_, &QToolButton::clicked, this, &Banner::dismiss);
  setVisible(false);
}

void Banner::showNotice(const QString& text, Level level) {
  if (shown_ && level < level_) {
    // A lesser notice (the end of a recording) does not hide an error: it goes below it.
    secondary_ = text;
    render();
    return;
  }
  repeats_ = shown_ && text == text_ ? repeats_ + 1 : 0;
  text_ = text;
  secondary_.clear();
  level_ = level;
  render();
  shown_ = true;
  if (bar_) bar_->setVisible(true);  // in a tool bar the bar shows and hides, not the widget
  else setVisible(true);
}

void Banner::render() {
  const Level level = level_;
  const char* style = level == Level::Error     ? "background:#5c1f1f;color:#ffe3e0;border:1px solid #c62828;"
                      : level == Level::Warning ? "background:#4d3d10;color:#fff3cf;border:1px solid #c9a227;"
                                                : "background:#1f3a5c;color:#e3efff;border:1px solid #4080dc;";
  setStyleSheet(QString("QFrame#banner{%1 border-radius:3px;} QLabel{color:inherit;background:transparent;border:0;}")
                    .arg(style));
  const QString prefix = level == Level::Error ? tr("Error: ") : level == Level::Warning ? tr("Warning: ") : QString();
  label_->setText(prefix + text_ + (repeats_ > 0 ? tr("  (×%1)").arg(repeats_ + 1) : QString()) +
                  (secondary_.isEmpty() ? QString() : "\n" + secondary_));
  label_->setToolTip(label_->text());
}

void Banner::dismiss() {
  if (!shown_) return;
  shown_ = false;
  repeats_ = 0;
  secondary_.clear();
  if (bar_) bar_->setVisible(false);
  else setVisible(false);
  emit dismissed();
}

QString Banner::text() const {
  if (!shown_) return {};
  return secondary_.isEmpty() ? text_ : text_ + "\n" + secondary_;
}

Banner* Banner::addToWindow(QMainWindow* window) {
  window->addToolBarBreak(Qt::TopToolBarArea);
  auto* bar = new QToolBar(tr("Notices"), window);
  bar->setObjectName("bannerToolbar");
  bar->setMovable(false);
  bar->setFloatable(false);
  bar->toggleViewAction()->setVisible(false);
  auto* banner = new Banner;
  banner->bar_ = bar;
  banner->setVisible(true);
  bar->addWidget(banner);
  window->addToolBar(Qt::TopToolBarArea, bar);
  bar->setVisible(false);
  return banner;
}

}  // namespace sightline::gui
