#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "sightline/pipeline/assist.hpp"
#include "sightline/pipeline/control_loop.hpp"
#include "sightline/pipeline/pipeline.hpp"

namespace fs = std::filesystem;
using namespace sightline;

namespace {
CameraModel testCamera() { return CameraModel::withFov(320, 240, 70, Mount{0.2, 25, 0, 0, 0, 0}); }

// A grey floor with a red block standing on it, whose base is at floor x = 1 m.
cv::Mat floorWithBlock(const GroundModel& g, double blockX_m) {
  cv::Mat img(g.height(), g.width(), CV_8UC3, cv::Scalar(120, 125, 130));
  cv::RNG rng(3);
  cv::Mat noise(img.size(), CV_8UC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 3);
  img += noise;
  const auto base = g.floorToPixel(blockX_m, 0.0);
  const int row = static_cast<int>(std::lround(base->y()));
  cv::rectangle(img, cv::Point(g.width() / 2 - 30, 0), cv::Point(g.width() / 2 + 30, row), cv::Scalar(30, 30, 200),
                cv::FILLED);
  return img;
}

struct RecordingLink : RobotLink {
  bool connect(std::string&) override { return true; }
  void disconnect() override {}
  void sendVelocity(const Twist& t) override {
    std::lock_guard lk(m);
    sent.push_back(t);
  }
  std::optional<Odometry> latestOdometry() const override {
    std::lock_guard lk(m);
    return odom;
  }
  std::optional<Odometry> odom;
  RobotStatus status() const override {
    std::lock_guard lk(m);
    return st;
  }
  RobotStatus st = connectedStatus();
  static RobotStatus connectedStatus() {
    RobotStatus s;
    s.state = LinkState::Connected;
    s.connectEpoch = 1;
    return s;
  }
  mutable std::mutex m;
  std::vector<Twist> sent;
};
}  // namespace

TEST(ParamTable, builtin_keysUnique_defaultsValid_everySpecDocumented) {
  const ParamTable& t = builtinParamTable();
  ASSERT_GT(t.specs().size(), 10u);
  std::set<std::string> keys;
  for (const auto& s : t.specs()) {
    EXPECT_TRUE(keys.insert(s.key).second) << s.key;
    EXPECT_FALSE(s.label.empty()) << s.key;
    EXPECT_FALSE(s.help.empty()) << s.key;
    EXPECT_FALSE(s.group.empty()) << s.key;
    EXPECT_NE(s.key.find('.'), std::string::npos) << s.key;
    if (s.type == ParamType::Choice) {
      EXPECT_LT(s.def, s.choices.size()) << s.key;
    } else {
      EXPECT_LE(s.min, s.def) << s.key;
      EXPECT_LE(s.def, s.max) << s.key;
    }
  }
  ParamValues v(&t);  // defaults pass their own validation
  for (const auto& s : t.specs()) EXPECT_EQ(v.set(s.key, v.get(s.key)), "") << s.key;
}

TEST(Pipeline, blockOnFloor_givesContactsAtItsBase) {
  const CameraModel cam = testCamera();
  Pipeline p(cam);
  ParamValues params(&builtinParamTable());
  Frame f;
  f.image = floorWithBlock(p.ground(), 1.0);
  std::string err;
  auto r = p.process(f, params, &err);
  ASSERT_TRUE(r) << err;
  EXPECT_EQ(r->seg.obstacleMask.size(), f.image.size());
  int hits = 0;
  for (const auto& c : r->seg.contacts) {
    if (!c.hit || std::abs(c.column - cam.width / 2) > 20) continue;
    ++hits;
    EXPECT_NEAR(c.range_m(), 1.0, 0.1) << "column " << c.column;
  }
  EXPECT_GT(hits, 30);
  EXPECT_GT(r->timing("total"), 0.0);
  // The block ahead is closer than the default slow-down distance: assisted mode brakes.
  EXPECT_LT(r->brakeScale, 1.0);
}

TEST(Pipeline, wrongFrameSize_isRefusedWithMessage) {
  Pipeline p(testCamera());
  ParamValues params(&builtinParamTable());
  Frame f;
  f.image = cv::Mat(100, 100, CV_8UC3, cv::Scalar::all(0));
  std::string err;
  EXPECT_FALSE(p.process(f, params, &err));
  EXPECT_NE(err.find("320x240"), std::string::npos) << err;
}

TEST(FrameSource, imageFolder_sortedByName_skipsUnreadable) {
  const fs::path dir = fs::temp_directory_path() / "sightline_folder_src";
  fs::remove_all(dir);
  fs::create_directories(dir);
  cv::Mat a(10, 12, CV_8UC3, cv::Scalar(1, 2, 3)), b(10, 12, CV_8UC1, cv::Scalar(7));
  cv::imwrite((dir / "b.png").string(), a);
  cv::imwrite((dir / "a.png").string(), b);
  { std::ofstream((dir / "c.png").string()) << "garbage"; }
  { std::ofstream((dir / "notes.txt").string()) << "ignored"; }
  std::string err;
  auto src = openImageFolder(dir.string(), err);
  ASSERT_TRUE(src) << err;
  EXPECT_EQ(src->frameCount(), 3);
  EXPECT_FALSE(src->finished());
  auto f1 = src->next(err);
  ASSERT_TRUE(f1);
  EXPECT_EQ(f1->name, "a");
  EXPECT_EQ(f1->image.type(), CV_8UC3);  // grey converted to BGR
  auto f2 = src->next(err);
  ASSERT_TRUE(f2);
  EXPECT_EQ(f2->name, "b");
  EXPECT_GT(f2->seq, f1->seq);
  err.clear();
  EXPECT_FALSE(src->next(err));
  EXPECT_NE(err.find("c.png"), std::string::npos) << err;
  EXPECT_TRUE(src->finished());
  EXPECT_FALSE(openImageFolder((dir / "nope").string(), err));
  EXPECT_NE(err.find("not a folder"), std::string::npos);
  EXPECT_FALSE(openFrameSource("bogus-source", err));
  fs::remove_all(dir);
}

TEST(FrameSource, videoFile_readsEveryFrameInOrder_missingFileIsRefused) {
  const fs::path path = fs::temp_directory_path() / "sightline_video_src.avi";
  {
    cv::VideoWriter w(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48));
    if (!w.isOpened()) GTEST_SKIP() << "OpenCV has no video writer backend here";
    for (int i = 0; i < 4; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(40 * i + 20)));
  }
  std::string err;
  auto src = openFrameSource(path.string(), err);
  ASSERT_TRUE(src) << err;
  EXPECT_FALSE(src->isLive());
  int n = 0;
  double lastMean = -1;
  while (auto f = src->next(err)) {
    EXPECT_EQ(f->image.size(), cv::Size(64, 48));
    EXPECT_EQ(f->seq, static_cast<std::uint64_t>(n));
    const double m = cv::mean(f->image)[0];
    EXPECT_GT(m, lastMean);  // frames come back in the order written
    lastMean = m;
    ++n;
  }
  EXPECT_EQ(n, 4);
  fs::remove(path);
  EXPECT_FALSE(openVideoFile(path.string(), err));
  EXPECT_NE(err.find("does not exist"), std::string::npos) << err;
}

TEST(PipelineWorker, processesNewestFrames_andAppliesParamsBetweenFrames) {
  const CameraModel cam = testCamera();
  const fs::path dir = fs::temp_directory_path() / "sightline_worker_src";
  fs::remove_all(dir);
  fs::create_directories(dir);
  AnalyticGroundModel g(cam);
  for (int i = 0; i < 5; ++i) cv::imwrite((dir / (std::to_string(i) + ".png")).string(), floorWithBlock(g, 1.0));
  std::string err;
  auto src = openImageFolder(dir.string(), err);
  ASSERT_TRUE(src);
  CaptureThread capture(std::move(src));
  ParamValues params(&builtinParamTable());
  PipelineWorker worker(cam, params);
  std::atomic<int> results{0};
  worker.setOnResult([&](FrameResultPtr r) {
    if (r) ++results;
  });
  worker.start(&capture);
  capture.start();
  for (int i = 0; i < 200 && !capture.finished(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  worker.stop();
  // Latest-wins: every frame is either processed or counted as dropped.
  EXPECT_GE(results.load(), 1);
  EXPECT_EQ(results.load() + static_cast<int>(capture.slot().dropped()), 5);
  ASSERT_TRUE(worker.latest());
  EXPECT_EQ(worker.latest()->params, params);
  fs::remove_all(dir);
}

TEST(ControlLoop, estopLatches_andManualCommandIsSent) {
  auto link = std::make_shared<RecordingLink>();
  ControlLoop loop;
  loop.setLink(link);
  loop.setMode(DriveMode::Manual);
  loop.operatorCommand({0.2, 0.1});
  auto out = loop.tick(monotonicSeconds());
  EXPECT_NEAR(out.command.v_mps, 0.2, 1e-9);
  loop.engageEstop();
  out = loop.tick(monotonicSeconds());
  EXPECT_EQ(out.command, Twist{});
  loop.operatorCommand({0.3, 0});
  EXPECT_EQ(loop.tick(monotonicSeconds()).command, Twist{});  // still latched
  // Released with the drive input still held: no motion until it returns to zero (deadman re-arm).
  EXPECT_EQ(loop.releaseEstop(), EstopState::Rearming);
  loop.operatorCommand({0.3, 0});
  EXPECT_EQ(loop.tick(monotonicSeconds()).command, Twist{});
  loop.operatorCommand({0, 0});
  loop.operatorCommand({0.3, 0});
  EXPECT_NEAR(loop.tick(monotonicSeconds()).command.v_mps, 0.3, 1e-9);
  // Stale operator input stops the robot.
  EXPECT_EQ(loop.tick(monotonicSeconds() + 5.0).command, Twist{});
  std::lock_guard lk(link->m);
  EXPECT_EQ(link->sent.size(), 6u);
}

TEST(ControlLoop, linkLost_holdsZero_andReconnectionForgetsTheCommand) {
  auto link = std::make_shared<RecordingLink>();
  ControlLoop loop;
  loop.setLink(link);
  loop.operatorCommand({0.25, 0});
  EXPECT_NEAR(loop.tick(monotonicSeconds()).command.v_mps, 0.25, 1e-9);
  {
    std::lock_guard lk(link->m);
    link->st.state = LinkState::Lost;
  }
  loop.operatorCommand({0.25, 0});
  auto out = loop.tick(monotonicSeconds());
  EXPECT_EQ(out.command, Twist{});
  EXPECT_NE(out.reason.find("lost"), std::string::npos) << out.reason;
  {
    std::lock_guard lk(link->m);
    link->st.state = LinkState::Connected;
    link->st.connectEpoch = 2;  // reconnected
  }
  // The command given before the reconnection is not replayed.
  EXPECT_EQ(loop.tick(monotonicSeconds()).command, Twist{});
  loop.operatorCommand({0.1, 0});
  EXPECT_NEAR(loop.tick(monotonicSeconds()).command.v_mps, 0.1, 1e-9);
}

TEST(ControlLoop, linkOdometry_isInterpolatedToFrameTimes) {
  auto link = std::make_shared<RecordingLink>();
  ControlLoop loop;
  loop.setLink(link);
  const double t0 = monotonicSeconds();
  for (int i = 0; i <= 2; ++i) {
    {
      std::lock_guard lk(link->m);
      link->st.odometryStale = false;
      link->odom = Odometry{t0 + 0.1 * i, {0.02 * i, 0, 0}, {0.2, 0}};
    }
    loop.tick(t0 + 0.1 * i);
  }
  const auto mid = loop.odometryAt(t0 + 0.15);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->pose.x_m, 0.03, 1e-9);
  EXPECT_FALSE(loop.odometryAt(t0 + 5.0));  // far beyond the last sample: unknown, not extrapolated
}

TEST(Assist, brakeScale_rampsWithTheFootprintsFreeTravelStraightAhead) {
  ParamValues p(&builtinParamTable());
  ASSERT_EQ(p.set("assist.stop_distance_m", 0.1), "");
  ASSERT_EQ(p.set("assist.slow_distance_m", 1.1), "");
  auto scaleWithWallAt = [&](double x, double y0, double y1) {
    OccupancyGrid g(4.0, 0.02);
    g.cells().setTo(OccupancyGrid::Free);
    for (double y = y0; y <= y1; y += 0.01) {
      int r, c;
      if (g.cellOf(x, y, r, c)) g.cells()(r, c) = OccupancyGrid::Occupied;
    }
    NavWorld w;
    w.build(g, nullptr, 0, {}, 0.1);
    return assistBrakeScale(assistEnvelope(w, p), p);
  };
  const double r = p.get("assist.half_width_m");
  EXPECT_NEAR(scaleWithWallAt(0.6 + r + 0.01, -1, 1), 0.5, 0.05);  // free travel 0.6 of 0.1 .. 1.1
  EXPECT_NEAR(scaleWithWallAt(0.2 + r, -1, 1), 0.1, 0.03);
  EXPECT_DOUBLE_EQ(scaleWithWallAt(0.05 + r, -1, 1), 0.0);
  EXPECT_DOUBLE_EQ(scaleWithWallAt(0.3, 0.6, 1.0), 1.0);  // beside the path: no braking
}

// Every typed parameter key the linked code declares names a parameter of the
// built-in table with the type it is read as (a typo fails here, not in a frame).
TEST(ParamTable, declaredKeys_allResolveInTheBuiltinTable) {
  const auto errors = checkDeclaredParamKeys(builtinParamTable());
  for (const auto& e : errors) ADD_FAILURE() << e;
}
