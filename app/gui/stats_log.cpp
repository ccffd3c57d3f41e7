#include "stats_log.hpp"

#include <algorithm>
#include <fstream>

#include <QTextStream>

#include "sightline/widgets/result_receiver.hpp"

namespace sightline::gui {
namespace {

// Resident set size of this process in MB (Linux /proc), -1 when unknown.
double residentMb() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = -1;
  if (!(f >> pages >> resident)) return -1;
  return static_cast<double>(resident) * 4096.0 / (1024.0 * 1024.0);
}

// The upper median, -1 for none.
double medianOf(std::vector<double>& v) {
  if (v.empty()) return -1;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

QString StatsLog::open(const QString& path, Session& session, int period_ms) {
  file_.setFileName(path);
  if (!file_.open(QIODevice::WriteOnly | QIODevice::Append | QIODevice::Text))
    return QStringLiteral("--stats-log: cannot write '%1': %2").arg(path, file_.errorString());
  session_ = &session;
  if (file_.size() == 0) {
    QByteArray header = "t_s,fps,total_ms_median,rss_mb,collisions,sim_s";
    for (const char* stage : kStages) header += QByteArray(",") + stage + "_ms_median";
    file_.write(header + "\n");
  }
  file_.flush();
  clock_.start();
  QObject::connect(&session.receiver(), &ResultReceiver::resultReady, &timer_, [this](const FrameResultPtr& r) {
    for (const auto& [name, ms] : r->timings_ms) {
      if (name == "total") totals_ms_.push_back(ms);
      for (size_t k = 0; k < kStages.size(); ++k)
        if (name == kStages[k]) stages_ms_[k].push_back(ms);
    }
  });
  QObject::connect(&timer_, &QTimer::timeout, &timer_, [this] { writeLine(); });
  timer_.start(period_ms);
  return {};
}

void StatsLog::writeLine() {
  const session::SessionStatus st = session_->status();
  const double t = clock_.elapsed() / 1000.0;
  const double fps = t > lastT_s_ ? static_cast<double>(st.framesProcessed - lastFrames_) / (t - lastT_s_) : 0.0;
  QTextStream out(&file_);
  out << QString::asprintf("%.1f,%.2f,%.3f,%.1f,%d,%.1f", t, fps, medianOf(totals_ms_), residentMb(),
                           st.simulated ? st.collisions : -1, st.simulated ? st.simTime_s : -1.0);
  for (std::vector<double>& v : stages_ms_) {
    out << QString::asprintf(",%.3f", medianOf(v));
    v.clear();
  }
  out << "\n";
  out.flush();
  file_.flush();  // a killed run keeps every line written so far
  lastFrames_ = st.framesProcessed;
  lastT_s_ = t;
  totals_ms_.clear();
}

}  // namespace sightline::gui
