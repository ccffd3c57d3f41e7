#include "sightline/session/recorder.hpp"

#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <thread>
#include <variant>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

namespace sightline::session {
namespace fs = std::filesystem;
namespace {

struct FrameItem {
  cv::Mat image;  // shares the result's pixels (immutable once published): no copy
  double t_s = 0;
  std::optional<Pose2D> pose;
};
enum class RowFile { Commands, Link };
struct RowItem {
  RowFile file;
  std::string line;  // complete, with its newline
};
struct ParamsItem {
  double t_s = 0;
  nlohmann::json values;
};
using Item = std::variant<FrameItem, RowItem, ParamsItem>;

// One line written and handed to the kernel at once: a kill -9 loses at most
// the line being written, never an earlier one.
bool writeLine(std::FILE* f, const std::string& line) {
  return f && std::fwrite(line.data(), 1, line.size(), f) == line.size() && std::fflush(f) == 0;
}

std::string csvSafe(std::string s) {
  for (char& c : s)
    if (c == ',' || c == '\n' || c == '\r' || c == '"') c = ' ';
  return s;
}

bool writeFileAtomic(const fs::path& path, const std::string& text, std::string& error) {
  const fs::path tmp = path.string() + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f || std::fwrite(text.data(), 1, text.size(), f) != text.size()) {
    if (f) std::fclose(f);
    error = "cannot write '" + tmp.string() + "'";
    return false;
  }
  std::fclose(f);
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) error = "cannot rename '" + tmp.string() + "': " + ec.message();
  return !ec;
}

}  // namespace

struct Recorder::Impl {
  fs::path dir;
  RecorderOptions opt;
  double t0_s = 0;
  std::FILE* poses = nullptr;
  std::FILE* commands = nullptr;
  std::FILE* link = nullptr;
  nlohmann::json params;  // {"initial": {...}, "changes": [...]}
  nlohmann::json lastValues;

  mutable std::mutex m;
  std::condition_variable cv, roomCv;
  std::deque<Item> queue;
  std::size_t queuedFrames = 0, queuedRows = 0;  // in the queue or being written
  bool stopping = false;
  bool stopped = false;
  RecorderStats stats;
  std::thread writer;

  // Writer-thread state.
  std::uint64_t nextFrame = 0;
  Pose2D lastPose;

  double lastT_s = 0;  // the newest time seen (under m)
  bool realTime = true;
  double duration() const { return realTime ? monotonicSeconds() - t0_s : lastT_s; }  // under m
  double rel(double t_s) {
    std::lock_guard lk(m);
    lastT_s = std::max(lastT_s, t_s - t0_s);
    return t_s - t0_s;
  }
  void push(Item item, bool isFrame);
  void run();
  void write(FrameItem& f);
  void write(const RowItem& r);
  void write(const ParamsItem& p);
  void fail(const std::string& e) {
    std::lock_guard lk(m);
    if (stats.error.empty()) stats.error = e;
  }
  void closeFiles() {
    for (std::FILE** f : {&poses, &commands, &link})
      if (*f) std::fclose(*f), *f = nullptr;
  }
};

std::unique_ptr<Recorder> Recorder::open(const std::string& dirName, const CameraModel& camera,
                                         const ParamValues& params, const RecorderOptions& opt, std::string& error) {
  if (dirName.empty()) {
    error = "no recording folder given";
    return nullptr;
  }
  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.dir = dirName;
  s.opt = opt;
  std::error_code ec;
  if (fs::exists(s.dir / "poses.csv", ec)) {
    error = "'" + dirName + "' already holds a recording (poses.csv); choose another folder";
    return nullptr;
  }
  fs::create_directories(s.dir / "images", ec);
  if (ec) {
    error = "cannot create recording folder '" + (s.dir / "images").string() + "': " + ec.message();
    return nullptr;
  }
  if (std::string e = writeCameraFile((s.dir / "camera.yaml").string(), camera); !e.empty()) {
    error = "recording '" + dirName + "': " + e;
    return nullptr;
  }
  s.poses = std::fopen((s.dir / "poses.csv").c_str(), "wb");
  s.commands = std::fopen((s.dir / "commands.csv").c_str(), "wb");
  s.link = std::fopen((s.dir / "link.jsonl").c_str(), "wb");
  if (!s.poses || !s.commands || !s.link || !writeLine(s.poses, "frame,t_s,x_m,y_m,theta_rad\n") ||
      !writeLine(s.commands, "t_s,v,w,source\n")) {
    s.closeFiles();
    error = "cannot write the CSV files of the recording in '" + dirName + "'";
    return nullptr;
  }
  s.lastValues = params.toJson()["values"];
  s.params = {{"format", "sightline-recording-params"}, {"version", 1}, {"initial", s.lastValues},
              {"changes", nlohmann::json::array()}};
  if (!writeFileAtomic(s.dir / "params.json", s.params.dump(2) + "\n", error)) {
    s.closeFiles();
    return nullptr;
  }
  s.realTime = std::isnan(opt.t0_s);
  s.t0_s = s.realTime ? monotonicSeconds() : opt.t0_s;
  s.stats.dir = dirName;
  s.stats.active = true;
  s.writer = std::thread([&s] { s.run(); });
  return std::unique_ptr<Recorder>(new Recorder(std::move(impl)));
}

Recorder::Recorder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Recorder::~Recorder() { stop(); }
const std::string& Recorder::dir() const { return impl_->stats.dir; }

void Recorder::Impl::push(Item item, bool isFrame) {
  {
    std::unique_lock lk(m);
    if (opt.waitWhenFull && isFrame)
      roomCv.wait(lk, [this] { return stopping || queuedFrames < opt.maxQueuedFrames || !stats.error.empty(); });
    if (stopping) return;
    if (isFrame) {
      if (queuedFrames >= opt.maxQueuedFrames || !stats.error.empty()) {
        ++stats.framesDropped;
        return;
      }
      ++queuedFrames;
    } else if (queuedRows >= opt.maxQueuedRows) {
      ++stats.rowsDropped;
      return;
    } else {
      ++queuedRows;
    }
    queue.push_back(std::move(item));
  }
  cv.notify_one();
}

void Recorder::addFrame(const FrameResultPtr& r) {
  if (!r || r->frame.image.empty()) return;
  impl_->push(FrameItem{r->frame.image, r->frame.t_s, r->frame.odomPose}, true);
}

void Recorder::addCommand(double t_s, const Twist& c, const std::string& source) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.4f,%.4f,%.4f,", impl_->rel(t_s), c.v_mps, c.w_radps);
  impl_->push(RowItem{RowFile::Commands, buf + csvSafe(source) + "\n"}, false);
}

void Recorder::addOdometry(const Odometry& o) {
  const nlohmann::json j{{"t_s", impl_->rel(o.t_s)}, {"type", "odometry"}, {"x_m", o.pose.x_m},
                         {"y_m", o.pose.y_m},       {"theta_rad", o.pose.theta_rad}, {"v_mps", o.twist.v_mps},
                         {"w_radps", o.twist.w_radps}};
  impl_->push(RowItem{RowFile::Link, j.dump() + "\n"}, false);
}

void Recorder::addLinkStatus(double t_s, const RobotStatus& st) {
  const nlohmann::json j{{"t_s", impl_->rel(t_s)},           {"type", "status"},
                         {"state", static_cast<int>(st.state)}, {"battery_v", st.battery_v},
                         {"packet_age_s", st.lastPacketAge_s}, {"bumped", st.bumped},
                         {"stalled", st.stalled},             {"estopped", st.estopped},
                         {"error", st.error}};
  impl_->push(RowItem{RowFile::Link, j.dump() + "\n"}, false);
}

void Recorder::addEvent(double t_s, const std::string& kind, const std::string& message) {
  const nlohmann::json j{{"t_s", impl_->rel(t_s)}, {"type", "event"}, {"kind", kind}, {"message", message}};
  impl_->push(RowItem{RowFile::Link, j.dump() + "\n"}, false);
}

void Recorder::paramsChanged(double t_s, const ParamValues& p) {
  impl_->push(ParamsItem{impl_->rel(t_s), p.toJson()["values"]}, false);
}

void Recorder::Impl::run() {
  for (;;) {
    std::unique_lock lk(m);
    cv.wait(lk, [this] { return stopping || !queue.empty(); });
    if (queue.empty()) break;  // stopping and drained
    Item item = std::move(queue.front());
    queue.pop_front();
    const bool isFrame = std::holds_alternative<FrameItem>(item);
    lk.unlock();
    std::visit([this](auto& it) { write(it); }, item);
    lk.lock();
    if (isFrame) --queuedFrames;
    else --queuedRows;
    roomCv.notify_all();
  }
}

void Recorder::Impl::write(FrameItem& f) {
  {
    std::lock_guard lk(m);
    if (!stats.error.empty()) return;
  }
  std::vector<uchar> png;
  if (!cv::imencode(".png", f.image, png)) return fail("cannot encode frame " + std::to_string(nextFrame) + " as PNG");
  char name[32];
  std::snprintf(name, sizeof name, "%06llu.png", static_cast<unsigned long long>(nextFrame));
  const fs::path final = dir / "images" / name, tmp = dir / "images" / (std::string(".") + name + ".part");
  std::FILE* out = std::fopen(tmp.c_str(), "wb");
  const bool ok = out && std::fwrite(png.data(), 1, png.size(), out) == png.size();
  if (out) std::fclose(out);
  if (!ok) return fail("cannot write '" + tmp.string() + "' (disk full?)");
  // Frames without odometry (a camera with no robot) keep the last known pose.
  if (f.pose) lastPose = *f.pose;
  char line[160];
  std::snprintf(line, sizeof line, "%llu,%.4f,%.5f,%.5f,%.6f\n", static_cast<unsigned long long>(nextFrame), rel(f.t_s),
                lastPose.x_m, lastPose.y_m, lastPose.theta_rad);
  // The pose row first: a pose without its image is harmless to readers, an
  // image without a pose is not (`process --poses` insists on one per frame).
  if (!writeLine(poses, line)) return fail("cannot write '" + (dir / "poses.csv").string() + "'");
  std::error_code ec;
  fs::rename(tmp, final, ec);
  if (ec) return fail("cannot rename '" + tmp.string() + "': " + ec.message());
  ++nextFrame;
  std::lock_guard lk(m);
  ++stats.framesWritten;
}

void Recorder::Impl::write(const RowItem& r) {
  std::FILE* f = r.file == RowFile::Commands ? commands : link;
  if (!writeLine(f, r.line)) return fail("cannot append to the recording's CSV / JSONL files in '" + dir.string() + "'");
  std::lock_guard lk(m);
  ++stats.rowsWritten;
}

void Recorder::Impl::write(const ParamsItem& p) {
  bool changed = false;
  for (auto it = p.values.begin(); it != p.values.end(); ++it) {
    if (lastValues.contains(it.key()) && lastValues[it.key()] == it.value()) continue;
    params["changes"].push_back({{"t_s", p.t_s}, {"key", it.key()}, {"value", it.value()}});
    changed = true;
  }
  if (!changed) return;
  lastValues = p.values;
  std::string err;
  if (!writeFileAtomic(dir / "params.json", params.dump(2) + "\n", err)) fail(err);
}

RecorderStats Recorder::stop() {
  Impl& s = *impl_;
  {
    std::lock_guard lk(s.m);
    if (s.stopped) return s.stats;
    s.stopping = true;
  }
  s.cv.notify_all();
  s.roomCv.notify_all();
  if (s.writer.joinable()) s.writer.join();
  s.closeFiles();
  RecorderStats st;
  {
    std::lock_guard lk(s.m);
    s.stopped = true;
    s.stats.active = false;
    s.stats.duration_s = s.duration();
    st = s.stats;
  }
  const nlohmann::json info{{"format", "sightline-recording"}, {"version", 1},
                            {"source", s.opt.sourceDescription}, {"frames", st.framesWritten},
                            {"frames_dropped_by_recorder", st.framesDropped}, {"rows", st.rowsWritten},
                            {"rows_dropped", st.rowsDropped}, {"duration_s", st.duration_s},
                            {"error", st.error}};
  std::string err;
  if (!writeFileAtomic(s.dir / "recording.json", info.dump(2) + "\n", err) && st.error.empty()) {
    std::lock_guard lk(s.m);
    s.stats.error = st.error = err;
  }
  return st;
}

RecorderStats Recorder::stats() const {
  std::lock_guard lk(impl_->m);
  RecorderStats st = impl_->stats;
  st.duration_s = impl_->duration();
  return st;
}

}  // namespace sightline::session
