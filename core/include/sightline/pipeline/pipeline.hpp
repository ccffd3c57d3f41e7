#pragma once
// The per-frame pipeline (synchronous) and the worker thread that runs it on
// the newest captured frame.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>

#include "sightline/common/latest_slot.hpp"
#include "sightline/geometry/ground_model.hpp"
#include "sightline/pipeline/frame_result.hpp"
#include "sightline/pipeline/frame_source.hpp"

namespace sightline {

struct ColourFloorModel;

// Every tunable of Sightline, from all modules: the single table behind the
// GUI's sliders, presets and `--set`.
const ParamTable& builtinParamTable();

// One frame in, one FrameResult out. Not thread-safe; one per worker.
class Pipeline {
 public:
  explicit Pipeline(const CameraModel& camera);
  ~Pipeline();
  void setCamera(const CameraModel& camera);
  const CameraModel& camera() const;
  const GroundModel& ground() const;
  // The frame must have the camera's size (an error message otherwise).
  FrameResultPtr process(const Frame& frame, const ParamValues& params, std::string* error = nullptr);
  void reset();
  // The colour detector's starting model (see ObstacleSegmenter::setFloorModel).
  void setFloorModel(const ColourFloorModel& model);
  // The robot link's bumper / motor-stall flags, given to the planner with the next frames.
  void setRobotContact(bool bumped, bool stalled);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Captures from a FrameSource in its own thread into a latest-wins slot.
class CaptureThread {
 public:
  explicit CaptureThread(std::unique_ptr<FrameSource> source);
  ~CaptureThread();  // stops and joins
  void start();
  void stop();
  LatestSlot<Frame>& slot() { return slot_; }
  bool finished() const { return finished_; }  // source ended or failed
  std::string error() const;
  FrameSource& source() { return *source_; }

 private:
  std::unique_ptr<FrameSource> source_;
  LatestSlot<Frame> slot_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, finished_{false};
  mutable std::mutex m_;
  std::string error_;
};

// Runs the pipeline on the newest frame from a CaptureThread, applying the
// parameter snapshot current at that moment; publishes each FrameResult to the
// callback (called on the worker thread) and keeps the latest for polling.
class PipelineWorker {
 public:
  PipelineWorker(const CameraModel& camera, ParamValues params);
  ~PipelineWorker();  // stops and joins
  void start(CaptureThread* capture);
  void stop();
  void setParams(const ParamValues& params);  // applied to the next frame
  ParamValues params() const;
  void setCamera(const CameraModel& camera);  // applied between frames
  void requestReset();                        // applied between frames
  void setFloorModel(const ColourFloorModel& model);  // applied between frames
  void setOnResult(std::function<void(FrameResultPtr)> cb);
  // Odometry for frames whose source does not carry it (cameras, video): the
  // pose at the frame's capture time, e.g. ControlLoop::odometryAt.
  void setOdometryLookup(std::function<std::optional<Pose2D>(double t_s)> lookup);
  // The link's (bumped, stalled) flags, read before each frame (Pipeline::setRobotContact).
  void setContactLookup(std::function<std::pair<bool, bool>()> lookup);
  FrameResultPtr latest() const;
  std::uint64_t processedCount() const { return processed_; }
  std::string lastError() const;

 private:
  void run();
  CaptureThread* capture_ = nullptr;
  std::unique_ptr<Pipeline> pipeline_;
  mutable std::mutex m_;
  ParamValues params_;
  std::optional<CameraModel> pendingCamera_;
  bool pendingReset_ = false;
  std::shared_ptr<const ColourFloorModel> pendingFloorModel_;
  std::function<void(FrameResultPtr)> onResult_;
  std::function<std::optional<Pose2D>(double)> odometryLookup_;
  std::function<std::pair<bool, bool>()> contactLookup_;
  FrameResultPtr latest_;
  std::string lastError_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> processed_{0};
};

}  // namespace sightline
