#pragma once
// --stats-log FILE: one CSV line every 10 s of wall time for soak runs
// (scripts/soak.sh): how long the GUI has run, frames per second over the
// interval, the median pipeline total of the results shown, resident memory,
// the simulator's collision count and time, then the median of each
// pipeline stage (kStages) so a slow total can be traced to its stage.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <QElapsedTimer>
#include <QFile>
#include <QString>
#include <QTimer>

#include "sightline/widgets/session.hpp"

namespace sightline::gui {

class StatsLog {
 public:
  // Opens (appends to) path; "" or the reason it cannot be written.
  QString open(const QString& path, Session& session, int period_ms = 10000);
  // Goes on with another session (File → Open recording… replaced it).
  void follow(Session& session) {
    if (session_) session_ = &session, lastFrames_ = 0;
  }

 static constexpr std::array<const char*, 6> kStages{"colour", "edge", "fusion", "contacts", "map", "control"};

 private:
  void writeLine();

  Session* session_ = nullptr;
  QFile file_;
  QTimer timer_;
  QElapsedTimer clock_;
  std::uint64_t lastFrames_ = 0;
  double lastT_s_ = 0;
  std::vector<double> totals_ms_;
  std::array<std::vector<double>, kStages.size()> stages_ms_;
};

}  // namespace sightline::gui
