#include "sightline/pipeline/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <mutex>

#include "sightline/control/arbiter.hpp"
#include "sightline/mapping/local_map.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/pipeline/assist.hpp"
#include "sightline/pipeline/undistort_stage.hpp"

namespace sightline {

const ParamTable& builtinParamTable() {
  static const ParamTable table = [] {
    ParamTable t;
    t.add(groundParams());
    t.add(perceptionParams());
    t.add(mappingParams());
    t.add(controlParams());
    t.add(assistParams());
    t.add(undistortParams());
    addControlRenames(t);
    for (const auto& k : retiredPerceptionKeys()) t.addRetired(k);
    return t;
  }();
  return table;
}

namespace {

// Drops a Mat's buffer when someone outside the result still shares it (a
// pane kept a header), so that reusing the result never writes into an image
// another thread reads.
void releaseIfShared(cv::Mat& m) {
  if (m.u && m.u->refcount > 1) m.release();
}

}  // namespace

// FrameResults recycled through the shared_ptr deleter: a published result is
// immutable while anyone holds it; when the last holder lets go it returns
// here with its image buffers, so the next frame writes into memory that is
// already mapped instead of fresh pages (the product path's page faults).
struct ResultPool {
  static constexpr size_t kMaxFree = 6;  // bounds memory when the GUI holds a few
  std::mutex m;
  std::vector<std::unique_ptr<FrameResult>> free;

  static std::shared_ptr<FrameResult> acquire(const std::shared_ptr<ResultPool>& pool) {
    std::unique_ptr<FrameResult> r;
    {
      std::lock_guard lk(pool->m);
      if (!pool->free.empty()) {
        r = std::move(pool->free.back());
        pool->free.pop_back();
      }
    }
    if (!r) r = std::make_unique<FrameResult>();
    std::weak_ptr<ResultPool> weak = pool;
    return {r.release(), [weak](FrameResult* p) {
              std::unique_ptr<FrameResult> owned(p);
              const auto pool = weak.lock();
              if (!pool) return;
              // Keep only the segmentation buffers; every other field starts afresh.
              SegmentationResult seg = std::move(owned->seg);
              *owned = FrameResult{};
              for (auto& [name, ev] : seg.evidence) releaseIfShared(ev.map);
              releaseIfShared(seg.intensity);
              releaseIfShared(seg.obstacleMask);
              owned->seg = std::move(seg);
              std::lock_guard lk(pool->m);
              if (pool->free.size() < kMaxFree) pool->free.push_back(std::move(owned));
            }};
  }
};

struct Pipeline::Impl {
  std::shared_ptr<ResultPool> pool = std::make_shared<ResultPool>();
  CameraModel camera;
  std::unique_ptr<GroundModel> ground;
  std::string groundKind = "analytic";  // the `ground.model` the table was built with
  ObstacleSegmenter segmenter;
  LocalMap localMap;  // evidence kept between frames by odometry
  PlannerHost planner;  // the chosen planner and its safety governor (stateful)
  bool bumped = false, stalled = false;  // the link's contact flags (setRobotContact)
  UndistortStage undistort;               // optional (undistort.enabled)
  bool undistorting = false;              // whether the last frame was undistorted
};

Pipeline::Pipeline(const CameraModel& camera) : impl_(std::make_unique<Impl>()) { setCamera(camera); }
Pipeline::~Pipeline() = default;
void Pipeline::setRobotContact(bool bumped, bool stalled) {
  impl_->bumped = bumped;
  impl_->stalled = stalled;
}

void Pipeline::setCamera(const CameraModel& camera) {
  impl_->camera = camera;
  impl_->ground = makeGroundModel(camera, impl_->groundKind);
  impl_->undistort.reset();
  impl_->segmenter.reset();
  impl_->localMap.reset();
  impl_->planner.reset();
}
const CameraModel& Pipeline::camera() const { return impl_->camera; }
const GroundModel& Pipeline::ground() const {
  return impl_->undistorting ? impl_->undistort.ground(*impl_->ground) : *impl_->ground;
}
void Pipeline::reset() {
  impl_->segmenter.reset();
  impl_->localMap.reset();
  impl_->planner.reset();
}
void Pipeline::setFloorModel(const ColourFloorModel& model) { impl_->segmenter.setFloorModel(model); }

FrameResultPtr Pipeline::process(const Frame& frame, const ParamValues& params, std::string* error) {
  using clock = std::chrono::steady_clock;
  const auto ms = [](clock::time_point a, clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  if (frame.image.empty() || frame.image.type() != CV_8UC3 || frame.image.cols != impl_->camera.width ||
      frame.image.rows != impl_->camera.height) {
    if (error) {
      *error = "frame " + (frame.name.empty() ? std::to_string(frame.seq) : frame.name) + " is " +
               std::to_string(frame.image.cols) + "x" + std::to_string(frame.image.rows) +
               " but the camera model is " + std::to_string(impl_->camera.width) + "x" +
               std::to_string(impl_->camera.height);
    }
    return nullptr;
  }
  if (const ParamTable* t = params.table(); t && t->find("ground.model")) {
    const std::string kind = params.getChoice("ground.model");
    if (kind != impl_->groundKind) {
      // Another ground model: the per-pixel table and everything learned in image
      // coordinates start again.
      impl_->ground = makeGroundModel(impl_->camera, kind);
      impl_->undistort.reset();
      impl_->groundKind = kind;
      impl_->segmenter.reset();
      impl_->localMap.reset();
    }
  }
  const std::shared_ptr<FrameResult> r = ResultPool::acquire(impl_->pool);
  const auto t0 = clock::now();
  // Optional undistortion (issue 9): everything after it sees the undistorted
  // image and camera; what was learned in the other image coordinates restarts.
  if (const bool on = UndistortStage::enabled(params); on != impl_->undistorting) {
    impl_->undistorting = on;
    impl_->segmenter.reset();
    impl_->localMap.reset();
  }
  const Frame in = impl_->undistorting ? impl_->undistort.apply(frame, impl_->camera) : frame;
  const GroundModel& gm = ground();
  const auto tu = clock::now();
  r->frame = in;
  r->params = params;
  impl_->segmenter.process(in, gm, params, r->seg);
  const auto t1 = clock::now();
  impl_->localMap.update(r->seg.contacts, frame.odomPose, frame.t_s, LocalMapSettings::fromParams(params));
  r->grid = impl_->localMap.toOccupancyGrid();
  const auto t2 = clock::now();
  r->planner = impl_->planner.step({&r->seg.contacts, &r->seg.intensity, &r->seg.obstacleMask, &gm,
                                     &r->grid, &impl_->localMap,
                                     RobotState{impl_->bumped, impl_->stalled, std::nullopt, frame.odomPose, frame.t_s}},
                                    params);
  r->force = r->planner.force;
  r->plannerCommand = r->planner.command;
  r->assist = assistEnvelope(impl_->planner.world(), params);
  r->brakeScale = assistBrakeScale(r->assist, params);
  const auto t3 = clock::now();
  r->timings_ms = r->seg.timings_ms;
  if (impl_->undistorting) r->timings_ms.emplace_back("undistort", ms(t0, tu));
  r->timings_ms.emplace_back("map", ms(t1, t2));
  r->timings_ms.emplace_back("control", ms(t2, t3));
  r->timings_ms.emplace_back("total", ms(t0, t3));
  r->processedAt_s = monotonicSeconds();
  return r;
}

// ---------------------------------------------------------------- capture

CaptureThread::CaptureThread(std::unique_ptr<FrameSource> source) : source_(std::move(source)) {}
CaptureThread::~CaptureThread() { stop(); }

void CaptureThread::start() {
  if (thread_.joinable()) return;
  stop_ = false;
  finished_ = false;
  thread_ = std::thread([this] {
    while (!stop_) {
      std::string err;
      auto f = source_->next(err);
      if (!err.empty()) {
        std::lock_guard lk(m_);
        error_ = err;
      }
      if (!f) {
        if (source_->finished()) break;
        continue;  // an unreadable input was skipped
      }
      slot_.put(std::move(*f));
    }
    finished_ = true;
    slot_.close();
  });
}

void CaptureThread::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

std::string CaptureThread::error() const {
  std::lock_guard lk(m_);
  return error_;
}

// ---------------------------------------------------------------- worker

PipelineWorker::PipelineWorker(const CameraModel& camera, ParamValues params)
    : pipeline_(std::make_unique<Pipeline>(camera)), params_(std::move(params)) {}
PipelineWorker::~PipelineWorker() { stop(); }

void PipelineWorker::start(CaptureThread* capture) {
  stop();
  capture_ = capture;
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void PipelineWorker::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void PipelineWorker::setParams(const ParamValues& params) {
  std::lock_guard lk(m_);
  params_ = params;
}
ParamValues PipelineWorker::params() const {
  std::lock_guard lk(m_);
  return params_;
}
void PipelineWorker::setCamera(const CameraModel& camera) {
  std::lock_guard lk(m_);
  pendingCamera_ = camera;
}
void PipelineWorker::requestReset() {
  std::lock_guard lk(m_);
  pendingReset_ = true;
}
void PipelineWorker::setFloorModel(const ColourFloorModel& model) {
  auto copy = std::make_shared<const ColourFloorModel>(model);
  std::lock_guard lk(m_);
  pendingFloorModel_ = std::move(copy);
}
void PipelineWorker::setOnResult(std::function<void(FrameResultPtr)> cb) {
  std::lock_guard lk(m_);
  onResult_ = std::move(cb);
}
void PipelineWorker::setOdometryLookup(std::function<std::optional<Pose2D>(double)> lookup) {
  std::lock_guard lk(m_);
  odometryLookup_ = std::move(lookup);
}
void PipelineWorker::setContactLookup(std::function<std::pair<bool, bool>()> lookup) {
  std::lock_guard lk(m_);
  contactLookup_ = std::move(lookup);
}
FrameResultPtr PipelineWorker::latest() const {
  std::lock_guard lk(m_);
  return latest_;
}
std::string PipelineWorker::lastError() const {
  std::lock_guard lk(m_);
  return lastError_;
}

void PipelineWorker::run() {
  while (!stop_) {
    auto frame = capture_->slot().take(std::chrono::milliseconds(50));
    if (!frame) {
      if (capture_->finished()) {
        // Drain: a finished source may still have one frame waiting.
        frame = capture_->slot().tryTake();
        if (!frame) break;
      } else {
        continue;
      }
    }
    ParamValues snapshot;
    {
      std::lock_guard lk(m_);
      if (pendingCamera_) {
        pipeline_->setCamera(*pendingCamera_);
        pendingCamera_.reset();
      }
      if (pendingReset_) {
        pipeline_->reset();
        pendingReset_ = false;
      }
      if (pendingFloorModel_) {
        pipeline_->setFloorModel(*pendingFloorModel_);
        pendingFloorModel_.reset();
      }
      snapshot = params_;
      if (!frame->odomPose && odometryLookup_) frame->odomPose = odometryLookup_(frame->t_s);
      if (contactLookup_) {
        const auto [bumped, stalled] = contactLookup_();
        pipeline_->setRobotContact(bumped, stalled);
      }
    }
    std::string err;
    std::shared_ptr<const FrameResult> result;
    try {
      auto r = pipeline_->process(*frame, snapshot, &err);
      if (r) {
        auto mut = std::const_pointer_cast<FrameResult>(r);
        mut->sourceDropped = capture_->slot().dropped();
        result = r;
      }
    } catch (const std::exception& e) {
      err = std::string("pipeline error: ") + e.what();
    }
    std::function<void(FrameResultPtr)> cb;
    {
      std::lock_guard lk(m_);
      if (!err.empty()) lastError_ = err;
      if (result) latest_ = result;
      cb = onResult_;
    }
    if (result) {
      ++processed_;
      if (cb) cb(result);
    }
  }
}

}  // namespace sightline
