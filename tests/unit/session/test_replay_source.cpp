// The replay source: frames in order with their recorded poses, never two in
// flight (nothing for the latest-wins slot to drop), the recorded rate as a
// lower bound, pause / step / seek / refresh / loop, the end without finishing,
// and a recording played through a live session.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>

#include "sightline/session/live_session.hpp"
#include "sightline/session/replay_source.hpp"

using namespace sightline;
using namespace sightline::session;
namespace fs = std::filesystem;

namespace {

// A recording of `n` frames `dt_s` apart, frame i's pose x = i / 10.
fs::path makeRecording(const std::string& name, int n, double dt_s) {
  const fs::path d = fs::temp_directory_path() / ("sightline_replay_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "images");
  CameraModel c = CameraModel::withFov(64, 48, 60.0);
  EXPECT_EQ(writeCameraFile((d / "camera.yaml").string(), c), "");
  std::ofstream poses(d / "poses.csv");
  poses << "frame,t_s,x_m,y_m,theta_rad\n";
  for (int i = 0; i < n; ++i) {
    char img[32];
    std::snprintf(img, sizeof img, "%06d.png", i);
    cv::imwrite((d / "images" / img).string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(i, 0, 0)));
    poses << i << "," << 5.0 + i * dt_s << "," << i / 10.0 << ",0,0\n";
  }
  return d;
}

// The next frame the source hands out within `timeout_s` (acknowledged as a pipeline would).
std::optional<Frame> take(ReplaySource& src, double timeout_s = 2.0, bool ack = true) {
  const double t0 = monotonicSeconds();
  while (monotonicSeconds() - t0 < timeout_s) {
    std::string err;
    auto f = src.next(err);
    EXPECT_EQ(err, "");
    if (f) {
      if (ack) src.frameConsumed(f->seq);
      return f;
    }
  }
  return std::nullopt;
}

}  // namespace

TEST(ReplaySource, detectsARecording_andRefusesOtherFolders) {
  const fs::path d = makeRecording("detect", 3, 0.1);
  EXPECT_TRUE(isRecordingFolder(d.string()));
  EXPECT_FALSE(isRecordingFolder((d / "images").string()));
  std::string err;
  EXPECT_FALSE(ReplaySource::open((d / "images").string(), err));
  EXPECT_NE(err.find("poses.csv"), std::string::npos) << err;
  // More images than poses cannot be matched.
  cv::imwrite((d / "images" / "000003.png").string(), cv::Mat(48, 64, CV_8UC3));
  EXPECT_FALSE(ReplaySource::open(d.string(), err));
  EXPECT_NE(err.find("4 images but only 3 poses"), std::string::npos) << err;
  fs::remove_all(d);
}

TEST(ReplaySource, handsOutEveryFrameInOrderWithItsPose_thenWaitsAtTheEnd) {
  const fs::path d = makeRecording("order", 6, 0.01);
  std::string err;
  auto src = ReplaySource::open(d.string(), err);
  ASSERT_TRUE(src) << err;
  EXPECT_EQ(src->frameCount(), 6);
  ASSERT_TRUE(src->camera());
  EXPECT_EQ(src->camera()->width, 64);
  src->setSpeed(0);
  for (int i = 0; i < 6; ++i) {
    auto f = take(*src);
    ASSERT_TRUE(f) << i;
    EXPECT_EQ(f->image.at<cv::Vec3b>(0, 0)[0], i);
    ASSERT_TRUE(f->odomPose);
    EXPECT_NEAR(f->odomPose->x_m, i / 10.0, 1e-9);
    EXPECT_EQ(src->state().shown, i);
  }
  EXPECT_FALSE(take(*src, 0.2));
  const ReplayState st = src->state();
  EXPECT_TRUE(st.atEnd);
  EXPECT_FALSE(st.playing);
  EXPECT_EQ(st.endCount, 1u);
  EXPECT_FALSE(src->finished());  // a seek can bring it back
  EXPECT_NEAR(st.duration_s, 0.05, 1e-9);
  src->setPlaying(true);  // play at the end starts over
  auto f = take(*src);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->name, "000000");
  fs::remove_all(d);
}

TEST(ReplaySource, neverHasTwoFramesInFlight_theNextWaitsForTheFirstToBeConsumed) {
  const fs::path d = makeRecording("gate", 4, 0.01);
  std::string err;
  auto src = ReplaySource::open(d.string(), err);
  ASSERT_TRUE(src) << err;
  src->setSpeed(0);
  auto first = take(*src, 2.0, false);
  ASSERT_TRUE(first);
  EXPECT_FALSE(take(*src, 0.2, false));  // not consumed yet: nothing more, not even when due
  src->frameConsumed(first->seq);
  auto second = take(*src);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->name, "000001");
  fs::remove_all(d);
}

TEST(ReplaySource, playsNoFasterThanRecorded_timesTheSpeed) {
  const fs::path d = makeRecording("rate", 8, 0.05);  // 0.35 s from first to last
  std::string err;
  auto src = ReplaySource::open(d.string(), err);
  ASSERT_TRUE(src) << err;
  double t0 = 0;
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(take(*src));
    if (i == 0) t0 = monotonicSeconds();
  }
  EXPECT_GE(monotonicSeconds() - t0, 0.33);
  src->setSpeed(2.0);
  src->seek(0);
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(take(*src));
    if (i == 0) t0 = monotonicSeconds();
  }
  EXPECT_GE(monotonicSeconds() - t0, 0.16);
  EXPECT_EQ(src->state().speed, 2.0);
  fs::remove_all(d);
}

TEST(ReplaySource, pauseStepSeekRefresh_andTheDiscontinuityCallback) {
  const fs::path d = makeRecording("seek", 10, 0.05);
  std::string err;
  auto src = ReplaySource::open(d.string(), err);
  ASSERT_TRUE(src) << err;
  int jumps = 0;
  src->setOnDiscontinuity([&] { ++jumps; });
  src->setPlaying(false);
  EXPECT_FALSE(take(*src, 0.2));  // paused before the first frame
  src->seek(7);
  auto f = take(*src);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->name, "000007");
  EXPECT_EQ(jumps, 1);
  EXPECT_FALSE(take(*src, 0.2));  // still paused
  src->step(-1);
  ASSERT_TRUE((f = take(*src)));
  EXPECT_EQ(f->name, "000006");
  EXPECT_EQ(jumps, 2);
  src->step(1);
  ASSERT_TRUE((f = take(*src)));
  EXPECT_EQ(f->name, "000007");
  EXPECT_EQ(jumps, 2);  // the next frame in order is no jump
  src->refresh();
  ASSERT_TRUE((f = take(*src)));
  EXPECT_EQ(f->name, "000007");
  src->step(-1);  // two clicks before the first step's frame went out: two frames back
  src->step(-1);
  ASSERT_TRUE((f = take(*src)));
  EXPECT_EQ(f->name, "000005");
  src->seek(1000);  // clamped to the last frame
  ASSERT_TRUE((f = take(*src)));
  EXPECT_EQ(f->name, "000009");
  EXPECT_NEAR(src->state().t_s, 0.45, 1e-9);
  fs::remove_all(d);
}

TEST(ReplaySource, loops_whenAsked) {
  const fs::path d = makeRecording("loop", 3, 0.01);
  std::string err;
  auto src = ReplaySource::open(d.string(), err);
  ASSERT_TRUE(src) << err;
  src->setSpeed(0);
  src->setLoop(true);
  std::vector<std::string> names;
  for (int i = 0; i < 5; ++i) {
    auto f = take(*src);
    ASSERT_TRUE(f);
    names.push_back(f->name);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"000000", "000001", "000002", "000000", "000001"}));
  EXPECT_EQ(src->state().endCount, 0u);
  fs::remove_all(d);
}

TEST(ReplaySource, aLiveSessionOnARecording_processesEveryFrameOnce_andReportsTheEnd) {
  const fs::path d = makeRecording("session", 12, 0.02);
  SessionOptions o;
  o.source = d.string();
  std::string err;
  auto s = LiveSession::create(o, err);
  ASSERT_TRUE(s) << err;
  ASSERT_TRUE(s->replay());
  EXPECT_TRUE(s->warnings().empty());  // the recording brings its camera
  EXPECT_EQ(s->camera().width, 64);
  std::atomic<int> results{0}, ends{0};
  std::atomic<std::uint64_t> dropped{0};
  s->addResultObserver([&](const FrameResultPtr& r) {
    ++results;
    dropped = r->sourceDropped;
  });
  s->addEventObserver([&](const SessionEvent& e) {
    if (e.kind == SessionEventKind::SourceEnded) ++ends;
  });
  s->start();
  const double t0 = monotonicSeconds();
  while (ends == 0 && monotonicSeconds() - t0 < 20) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  s->stop();
  EXPECT_EQ(results, 12);
  EXPECT_EQ(dropped, 0u);
  EXPECT_EQ(ends, 1);
  fs::remove_all(d);
}

TEST(ReplaySource, aPlainImageFolder_playsEveryFrameWithoutPoses) {
  const fs::path d = makeRecording("plain", 5, 0.01);
  std::string err;
  EXPECT_FALSE(ReplaySource::openImageFolder(d.string(), err));  // the recording's top folder holds no image
  EXPECT_NE(err.find("no image files"), std::string::npos) << err;
  auto src = ReplaySource::openImageFolder((d / "images").string(), err);
  ASSERT_TRUE(src) << err;
  EXPECT_FALSE(src->camera());
  for (int i = 0; i < 5; ++i) {
    auto f = take(*src);
    ASSERT_TRUE(f);
    EXPECT_FALSE(f->odomPose);
    EXPECT_EQ(f->image.at<cv::Vec3b>(0, 0)[0], i);
  }
  EXPECT_FALSE(take(*src, 0.2));
  EXPECT_TRUE(src->state().atEnd);
  fs::remove_all(d);
}

TEST(ReplaySource, aFolderWithoutCamera_givesTheDefaultCameraWarning) {
  const fs::path d = makeRecording("nocam", 2, 0.01);
  SessionOptions o;
  o.source = (d / "images").string();  // a plain image folder
  std::string err;
  auto s = LiveSession::create(o, err);
  ASSERT_TRUE(s) << err;
  ASSERT_TRUE(s->replay());  // a plain folder plays with the same controls
  EXPECT_FALSE(s->replay()->recording().hasPoses);
  EXPECT_EQ(s->replay()->state().speed, 0.0);  // as fast as processed: no recorded rate
  ASSERT_EQ(s->warnings().size(), 1u);
  EXPECT_NE(s->warnings()[0].find("--camera"), std::string::npos);
  o.source = (d / "nothing-here").string();
  EXPECT_FALSE(LiveSession::create(o, err));
  // The source is named once, not "source 'X': no such source 'X'".
  const std::string quoted = "'" + o.source + "'";
  EXPECT_EQ(err.find(quoted), err.rfind(quoted)) << err;
  fs::remove_all(d);
}

TEST(ReplaySource, indexRecording_givesWhatReadRecordingGivesForTheSameFolder) {
  const fs::path d = makeRecording("index", 3, 0.1);
  std::string err;
  const auto read = readRecording(d.string(), err);
  ASSERT_TRUE(read) << err;
  std::ifstream in(d / "poses.csv", std::ios::binary);
  const std::string poses((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto index = indexRecording(d.string(), read->camera, poses, read->images, err);
  ASSERT_TRUE(index) << err;
  EXPECT_EQ(index->images, read->images);
  ASSERT_EQ(index->poses.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(index->poses[i].frame, read->poses[i].frame);
    EXPECT_EQ(index->poses[i].t_s, read->poses[i].t_s);
    EXPECT_EQ(index->poses[i].pose.x_m, read->poses[i].pose.x_m);
  }
  EXPECT_EQ(index->camera.fx, read->camera.fx);
  EXPECT_EQ(index->warning, "");
  fs::remove_all(d);
}

TEST(ReplaySource, indexRecording_withoutFiles_cutsATornLastLine_andNamesThePosesFileInItsErrors) {
  const CameraModel cam = CameraModel::withFov(64, 48, 60.0);
  const std::vector<std::string> images{"rec/images/000000.png", "rec/images/000001.png"};
  const std::string header = "frame,t_s,x_m,y_m,theta_rad\n";
  std::string err;
  // A torn third row: left out with a warning; the extra pose without an image is dropped.
  auto r = indexRecording("rec", cam, header + "0,1.0,0,0,0\n1,1.1,0,0,0\n2,1.2,0", images, err);
  ASSERT_TRUE(r) << err;
  EXPECT_EQ(r->poses.size(), 2u);
  EXPECT_NE(r->warning.find("incomplete"), std::string::npos) << r->warning;
  // A damaged row: the error names the poses file and the line.
  EXPECT_FALSE(indexRecording("rec", cam, header + "0,1.0,0,0,0\nxx,1.1,0,0,0\n", images, err));
  EXPECT_NE(err.find("poses file '" + (fs::path("rec") / "poses.csv").string() + "'"), std::string::npos) << err;
  EXPECT_NE(err.find("line 3"), std::string::npos) << err;
  // More images than poses, and no image at all: errors that name the recording.
  EXPECT_FALSE(indexRecording("rec", cam, header + "0,1.0,0,0,0\n", images, err));
  EXPECT_NE(err.find("recording 'rec': 2 images but only 1 poses"), std::string::npos) << err;
  EXPECT_FALSE(indexRecording("rec", cam, header + "0,1.0,0,0,0\n", {}, err));
  EXPECT_NE(err.find("recording 'rec': images/ holds no image"), std::string::npos) << err;
}
