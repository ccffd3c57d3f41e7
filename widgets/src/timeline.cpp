#include "sightline/widgets/timeline.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QShortcut>
#include <QSlider>
#include <QStyle>
#include <QTimer>
#include <QToolButton>

#include "sightline/session/replay_source.hpp"

namespace sightline::gui {

Timeline::Timeline(session::ReplaySource& replay, QWidget* parent) : QWidget(parent), replay_(replay) {
  setObjectName("timeline");
  auto* row = new QHBoxLayout(this);
  row->setContentsMargins(6, 2, 6, 2);
  auto button = [this, row](QStyle::StandardPixmap icon, const QString& name, const QString& tip) {
    auto* b = new QToolButton;
    b->setIcon(style()->standardIcon(icon));
    b->setObjectName(name);
    b->setToolTip(tip);
    b->setFocusPolicy(Qt::NoFocus);  // the arrow keys stay with driving
    row->addWidget(b);
    return b;
  };
  back_ = button(QStyle::SP_MediaSkipBackward, "timelineStepBack", tr("Step one frame back (Ctrl+Left)"));
  play_ = button(QStyle::SP_MediaPause, "timelinePlay", tr("Play / pause (Ctrl+P)"));
  fwd_ = button(QStyle::SP_MediaSkipForward, "timelineStepForward", tr("Step one frame forward (Ctrl+Right)"));
  slider_ = new QSlider(Qt::Horizontal);
  slider_->setObjectName("timelineSlider");
  slider_->setFocusPolicy(Qt::NoFocus);
  slider_->setRange(0, static_cast<int>(std::max<long long>(0, replay.frameCount() - 1)));
  slider_->setToolTip(tr("Drag or click to seek"));
  row->addWidget(slider_, 1);
  label_ = new QLabel;
  label_->setObjectName("timelineLabel");
  label_->setMinimumWidth(label_->fontMetrics().horizontalAdvance("frame 00000 / 00000 · 0000.0 / 0000.0 s · end"));
  row->addWidget(label_);
  speed_ = new QComboBox;
  speed_->setObjectName("timelineSpeed");
  speed_->setFocusPolicy(Qt::NoFocus);
  speed_->setToolTip(tr("Playback speed against the recorded rate; 'as fast as processed' never waits"));
  for (const auto& [text, factor] : {std::pair{"¼×", 0.25}, {"½×", 0.5}, {"1×", 1.0}, {"2×", 2.0}, {"4×", 4.0},
                                     {"as fast as processed", 0.0}})
    speed_->addItem(QString::fromUtf8(text), factor);
  const int current = speed_->findData(replay.state().speed);
  speed_->setCurrentIndex(current >= 0 ? current : 2);
  row->addWidget(speed_);
  loop_ = new QCheckBox(tr("Loop"));
  loop_->setObjectName("timelineLoop");
  loop_->setFocusPolicy(Qt::NoFocus);
  row->addWidget(loop_);

  connect(play_, &QToolButton::clicked, this, &Timeline::togglePlay);
  connect(back_, &QToolButton::clicked, this, [this] { replay_.step(-1); refresh(); });
  connect(fwd_, &QToolButton::clicked, this, [this] { replay_.step(1); refresh(); });
  // Seek while dragging (one frame in flight at a time, so a fast drag cannot pile up) and on a click.
  connect(slider_, &QSlider::sliderMoved, this, [this](int v) { replay_.seek(v); });
  connect(slider_, &QSlider::actionTriggered, this, [this](int action) {
    if (action != QAbstractSlider::SliderMove) QTimer::singleShot(0, this, [this] { replay_.seek(slider_->value()); });
  });
  connect(speed_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int) { replay_.setSpeed(speed_->currentData().toDouble()); });
  connect(loop_, &QCheckBox::toggled, this, [this](bool on) { replay_.setLoop(on); });
  for (const auto& [key, fn] : std::initializer_list<std::pair<const char*, std::function<void()>>>{
           {"Ctrl+P", [this] { togglePlay(); }},
           {"Ctrl+Left", [this] { back_->click(); }},
           {"Ctrl+Right", [this] { fwd_->click(); }}}) {
    auto* sc = new QShortcut(QKeySequence(QString::fromLatin1(key)), this);
    sc->setContext(Qt::WindowShortcut);
    connect(sc, &QShortcut::activated, this, fn);
  }
  timer_ = new QTimer(this);
  timer_->setInterval(100);
  connect(timer_, &QTimer::timeout, this, &Timeline::refresh);
  timer_->start();
  refresh();
}

void Timeline::togglePlay() {
  replay_.setPlaying(!replay_.state().playing);
  refresh();
}

void Timeline::refresh() {
  const session::ReplayState st = replay_.state();
  play_->setIcon(style()->standardIcon(st.playing ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
  play_->setToolTip(st.playing ? tr("Pause (Ctrl+P)") : tr("Play (Ctrl+P)"));
  if (!slider_->isSliderDown() && st.shown >= 0) {
    const QSignalBlocker block(slider_);
    slider_->setValue(static_cast<int>(st.shown));
  }
  label_->setText(tr("frame %1 / %2 · %3 / %4 s%5")
                      .arg(st.shown + 1)
                      .arg(st.count)
                      .arg(st.t_s, 0, 'f', 1)
                      .arg(st.duration_s, 0, 'f', 1)
                      .arg(st.atEnd ? tr(" · end") : QString()));
}

}  // namespace sightline::gui
