// The recorder: the folder layout `process --poses` and the replay source read,
// crash safety (a torn last row is left out on read-back, nothing earlier is
// lost), never blocking its caller, refusing to overwrite a recording, and a
// live session recording its own frames.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "support/wait.hpp"
#include "sightline/common/pose_file.hpp"
#include "sightline/pipeline/pipeline.hpp"
#include "sightline/session/live_session.hpp"
#include "sightline/session/recorder.hpp"
#include "sightline/session/replay_source.hpp"

using namespace sightline;
using namespace sightline::session;
namespace fs = std::filesystem;

namespace {
using sightline::test::waitFor;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sightline_rec_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

CameraModel smallCamera() {
  CameraModel c;
  c.width = 64;
  c.height = 48;
  c.fx = c.fy = 60;
  c.cx = 31.5;
  c.cy = 23.5;
  return c;
}

FrameResultPtr result(int i, double t_s) {
  auto r = std::make_shared<FrameResult>();
  r->frame.image = cv::Mat(48, 64, CV_8UC3, cv::Scalar(i * 10 % 255, 50, 200));
  r->frame.t_s = t_s;
  r->frame.odomPose = Pose2D{0.1 * i, -0.05 * i, 0.01 * i};
  return r;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}


const ParamSpec& aDoubleParam() {
  for (const auto& s : builtinParamTable().specs())
    if (s.type == ParamType::Double && s.max > s.min) return s;
  throw std::runtime_error("no double parameter");
}
double otherValue(const ParamSpec& s) { return s.def == s.max ? s.min : s.max; }

}  // namespace

TEST(Recorder, writesTheRenderLayout_thatPoseFilesAndTheReplayRead) {
  const fs::path dir = freshDir("layout");
  std::string err;
  ParamValues params(&builtinParamTable());
  auto rec = Recorder::open(dir.string(), smallCamera(), params, {}, err);
  ASSERT_TRUE(rec) << err;
  const double t0 = monotonicSeconds();
  for (int i = 0; i < 5; ++i) {
    rec->addFrame(result(i, t0 + 0.1 * i));
    // The writer runs beside us; a frame each 10 ms is well within what it keeps up with.
    ASSERT_TRUE(waitFor([&] { return rec->stats().framesWritten == static_cast<std::uint64_t>(i + 1); }, 5.0));
  }
  rec->addCommand(t0 + 0.2, Twist{0.3, -0.1}, "manual, keys");
  rec->addOdometry(Odometry{t0 + 0.25, Pose2D{1, 2, 0.5}, Twist{0.3, 0}});
  RobotStatus st;
  st.battery_v = 12.5;
  rec->addLinkStatus(t0 + 0.3, st);
  rec->addEvent(t0 + 0.35, "link changed", "connected");
  ParamValues changed = params;
  const ParamSpec& spec = aDoubleParam();
  ASSERT_EQ(changed.set(spec.key, otherValue(spec)), "");
  rec->paramsChanged(t0 + 0.4, changed);
  const RecorderStats stats = rec->stop();
  EXPECT_EQ(stats.framesWritten, 5u);
  EXPECT_EQ(stats.framesDropped, 0u);
  EXPECT_TRUE(stats.error.empty()) << stats.error;

  std::vector<TimedPose> poses;
  ASSERT_EQ(readPoseFile((dir / "poses.csv").string(), poses), "");
  ASSERT_EQ(poses.size(), 5u);
  EXPECT_NEAR(poses[3].pose.x_m, 0.3, 1e-4);
  EXPECT_GE(poses[4].t_s, poses[0].t_s + 0.35);  // times since the start, in frame order
  EXPECT_EQ(listImageFiles((dir / "images").string()).size(), 5u);
  EXPECT_EQ(cv::imread((dir / "images" / "000002.png").string()).cols, 64);
  const CameraFileResult cam = readCameraFile((dir / "camera.yaml").string());
  ASSERT_TRUE(cam.camera) << cam.error;
  EXPECT_EQ(cam.camera->width, 64);

  const std::string commands = slurp(dir / "commands.csv");
  EXPECT_EQ(commands.rfind("t_s,v,w,source\n", 0), 0u);
  EXPECT_NE(commands.find("0.3000,-0.1000,manual  keys\n"), std::string::npos) << commands;  // the comma cannot split the row
  std::istringstream link(slurp(dir / "link.jsonl"));
  std::string line;
  std::vector<std::string> types;
  while (std::getline(link, line)) types.push_back(nlohmann::json::parse(line).at("type"));
  EXPECT_EQ(types, (std::vector<std::string>{"odometry", "status", "event"}));
  const auto pj = nlohmann::json::parse(slurp(dir / "params.json"));
  ASSERT_EQ(pj.at("changes").size(), 1u);  // only the key that changed
  EXPECT_EQ(pj["changes"][0]["key"], spec.key);
  EXPECT_NEAR(pj["changes"][0]["t_s"].get<double>(), 0.4, 0.05);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir / "recording.json")).at("frames"), 5);

  auto replay = readRecording(dir.string(), err);
  ASSERT_TRUE(replay) << err;
  EXPECT_EQ(replay->images.size(), 5u);
  EXPECT_TRUE(replay->warning.empty());
  fs::remove_all(dir);
}

TEST(Recorder, aTornLastRow_isLeftOutOnReadBack_andEverythingBeforeItStays) {
  const fs::path dir = freshDir("torn");
  std::string err;
  auto rec = Recorder::open(dir.string(), smallCamera(), ParamValues(&builtinParamTable()), {}, err);
  ASSERT_TRUE(rec) << err;
  const double t0 = monotonicSeconds();
  for (int i = 0; i < 4; ++i) rec->addFrame(result(i, t0 + 0.05 * i));
  ASSERT_TRUE(waitFor([&] { return rec->stats().framesWritten == 4; }, 5.0));
  // The rows are in the file before stop(): what a kill -9 would leave.
  std::vector<TimedPose> poses;
  ASSERT_EQ(readPoseFile((dir / "poses.csv").string(), poses), "");
  EXPECT_EQ(poses.size(), 4u);
  rec->stop();
  // Simulate a kill in the middle of writing a fifth row.
  {
    std::ofstream(dir / "poses.csv", std::ios::app) << "4,0.20";
  }
  auto r = readRecording(dir.string(), err);
  ASSERT_TRUE(r) << err;
  EXPECT_EQ(r->poses.size(), 4u);
  EXPECT_EQ(r->images.size(), 4u);
  EXPECT_NE(r->warning.find("incomplete"), std::string::npos) << r->warning;
  // A damaged row in the middle is an error that names the file and line.
  std::string text = slurp(dir / "poses.csv");
  text.replace(text.find("\n2,"), 3, "\nxx,");
  std::ofstream(dir / "poses.csv", std::ios::trunc) << text;
  EXPECT_FALSE(readRecording(dir.string(), err));
  EXPECT_NE(err.find("line 4"), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(Recorder, neverBlocks_aFullQueueDropsAndCounts) {
  const fs::path dir = freshDir("full");
  std::string err;
  RecorderOptions opt;
  opt.maxQueuedFrames = 2;
  auto rec = Recorder::open(dir.string(), smallCamera(), ParamValues(&builtinParamTable()), opt, err);
  ASSERT_TRUE(rec) << err;
  // A large frame makes each PNG slow: 200 offered at once cannot all be queued.
  auto big = std::make_shared<FrameResult>();
  big->frame.image = cv::Mat(960, 1280, CV_8UC3);
  cv::randu(big->frame.image, 0, 255);
  for (int i = 0; i < 200; ++i) {
    rec->addFrame(big);
    rec->addCommand(monotonicSeconds(), Twist{0.1, 0}, "test");  // rows have their own room, frames do not take it
  }
  const RecorderStats st = rec->stop();
  EXPECT_EQ(st.rowsWritten, 200u);
  EXPECT_EQ(st.rowsDropped, 0u);
  EXPECT_GT(st.framesDropped, 0u);
  EXPECT_EQ(st.framesWritten + st.framesDropped, 200u);
  std::vector<TimedPose> poses;
  ASSERT_EQ(readPoseFile((dir / "poses.csv").string(), poses), "");
  EXPECT_EQ(poses.size(), st.framesWritten);  // numbered consecutively: dropped frames leave no gap
  fs::remove_all(dir);
}

TEST(Recorder, refusesAFolderThatHoldsARecording_andAnUnwritableOne) {
  const fs::path dir = freshDir("twice");
  std::string err;
  auto rec = Recorder::open(dir.string(), smallCamera(), ParamValues(&builtinParamTable()), {}, err);
  ASSERT_TRUE(rec) << err;
  rec->stop();
  EXPECT_FALSE(Recorder::open(dir.string(), smallCamera(), ParamValues(&builtinParamTable()), {}, err));
  EXPECT_NE(err.find("already holds a recording"), std::string::npos) << err;
  std::ofstream(dir / "plain-file") << "x";
  EXPECT_FALSE(Recorder::open((dir / "plain-file" / "sub").string(), smallCamera(),
                              ParamValues(&builtinParamTable()), {}, err));
  EXPECT_NE(err.find("plain-file"), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(Recorder, aLiveSessionRecordsItsFramesCommandsAndParameters) {
  const fs::path dir = freshDir("session");
  SessionOptions o;
  o.scenario = "corridor";
  o.simLink = "direct";
  o.width = 160;
  o.height = 120;
  o.fps = 30;
  std::string err;
  auto s = LiveSession::create(o, err);
  ASSERT_TRUE(s) << err;
  ASSERT_EQ(s->startRecording(dir.string()), "");
  EXPECT_NE(s->startRecording(dir.string()), "");  // once at a time
  s->start();
  ASSERT_TRUE(waitFor([&] { return s->recordingStats()->framesWritten >= 5; }, 20.0));
  ParamValues p = s->params();
  const ParamSpec& spec = aDoubleParam();
  ASSERT_EQ(p.set(spec.key, otherValue(spec)), "");
  s->setParams(p);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto stats = s->stopRecording();
  s->stop();
  ASSERT_TRUE(stats);
  EXPECT_FALSE(s->stopRecording());
  auto r = readRecording(dir.string(), err);
  ASSERT_TRUE(r) << err;
  EXPECT_EQ(r->images.size(), stats->framesWritten);
  EXPECT_EQ(r->camera.width, 160);
  std::istringstream cmds(slurp(dir / "commands.csv"));
  std::string line;
  int rows = 0;
  while (std::getline(cmds, line)) ++rows;
  EXPECT_GE(rows, 2);  // header + the monitor's 10 Hz rows
  EXPECT_NE(slurp(dir / "link.jsonl").find("\"odometry\""), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir / "params.json")).at("changes").size(), 1u);
  fs::remove_all(dir);
}

TEST(Recorder, aSteppedSession_recordsEveryFrameAndTickInSimulatedSeconds) {
  const fs::path dir = freshDir("stepped");
  SessionOptions o;
  o.scenario = "corridor";
  o.stepped = true;
  o.simLink = "direct";
  o.width = 160;
  o.height = 120;
  o.fps = 10;
  o.recordDir = dir.string();
  std::string err;
  auto s = LiveSession::create(o, err);
  ASSERT_TRUE(s) << err;
  for (int k = 0; k < 20; ++k) s->stepControlPeriod();  // 0 .. 0.95 simulated s at 20 Hz
  const auto st = s->stopRecording();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->framesWritten, 10u);  // frames at 0, 0.1 … 0.9 s: none dropped in simulated time
  EXPECT_NEAR(st->duration_s, 0.95, 1e-6);
  std::vector<TimedPose> poses;
  ASSERT_EQ(readPoseFile((dir / "poses.csv").string(), poses), "");
  ASSERT_EQ(poses.size(), 10u);
  EXPECT_NEAR(poses[9].t_s, 0.9, 1e-4);
  std::istringstream cmds(slurp(dir / "commands.csv"));
  std::string line;
  int rows = -1;  // the header
  while (std::getline(cmds, line)) ++rows;
  EXPECT_EQ(rows, 20);
  // A recording folder given at creation that cannot be written refuses the session.
  o.recordDir = dir.string();  // already holds one
  EXPECT_FALSE(LiveSession::create(o, err));
  EXPECT_NE(err.find("already holds a recording"), std::string::npos) << err;
  fs::remove_all(dir);
}
