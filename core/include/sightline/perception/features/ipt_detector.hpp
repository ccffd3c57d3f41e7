#pragma once
// Bonin-Font & Ortiz's obstacle detector (seed 004): features tracked over a
// short history, a pair of views chosen by camera baseline, the IPT
// classifier (floor / obstacle, beta = 20 mm) and obstacle edges traced down
// to their floor contacts, giving an evidence map.
//
// IptFeatureChain is the geometry-only chain (any 6-DoF camera pose over a
// floor at z = 0: a robot's odometry through its mount, or a hand-held
// camera's poses); IptDetector is the Detector that feeds it from
// DetectorInput (the frame's odometry pose and the ground model's camera).
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/geometry/ground_model.hpp"
#include "sightline/perception/detector.hpp"
#include "sightline/perception/features/contact_tracer.hpp"
#include "sightline/perception/features/feature_tracker.hpp"
#include "sightline/perception/features/ipt.hpp"

namespace sightline::features {

struct ChainParams {
  TrackerParams tracker;
  IptClassifierParams ipt;
  ContactParams contact;
  // Pair selection: the most recent earlier frame whose camera centre is at
  // least targetBaseline_m away (seed 004 sec. 4: frames far enough apart
  // "that the effect of the IPT was noticeable"); failing that the oldest
  // with at least minBaseline_m; none: no pair, neutral evidence.
  double targetBaseline_m = 0.06;
  double minBaseline_m = 0.03;
  int maxAge = 20;  // frames (< FeatureTracker::kMaxHistory)
};

// Reads "ipt.*" parameters.
ChainParams chainParamsFrom(const ParamValues& v);

class IptFeatureChain {
 public:
  void reset();
  // One frame: 8-bit grey, the camera's intrinsics / distortion, and its pose
  // (nullopt: no odometry for this frame, so no pair).
  void process(const cv::Mat& gray, const CameraModel& cam, const std::optional<CameraPose3D>& pose,
               const ChainParams& p);

  bool hasPair() const { return pairAge_ > 0; }
  int pairAge() const { return pairAge_; }  // frames between the two views, 0 = no pair
  double pairBaseline_m() const { return pairBaseline_m_; }
  // Classified features of the current pair (current-view pixels in curPx).
  const std::vector<ClassifiedFeature>& features() const { return classified_; }
  const std::vector<Contact>& contacts() const { return contacts_; }
  // Floor point (world frame) of each contact, NaN where its ray misses the floor.
  const std::vector<Eigen::Vector2d>& contactFloor() const { return contactFloor_; }
  const cv::Mat1f& evidence() const { return evidence_; }  // 1 obstacle, 0 floor or neutral
  const cv::Mat1b& labels() const { return labels_; }      // kLabelNeutral / kLabelFloor / kLabelObstacle
  const cv::Mat1b& edges() const { return tracer_.edges(); }
  const std::map<std::string, double>& diagnostics() const { return diag_; }

 private:
  void neutral(const cv::Size& size, const char* reason);
  int choosePair(const ChainParams& p, double& baseline_m) const;

  FeatureTracker tracker_;
  IptClassifier classifier_;
  ContactTracer tracer_;
  std::array<std::optional<CameraPose3D>, FeatureTracker::kMaxHistory> poses_;
  long frame_ = -1;
  int pairAge_ = 0;
  double pairBaseline_m_ = 0;
  std::vector<cv::Point2f> refPx_, curPx_;
  std::vector<ClassifiedFeature> classified_;
  std::vector<Contact> contacts_;
  std::vector<Eigen::Vector2d> contactFloor_;
  cv::Mat1f evidence_;
  cv::Mat1b labels_;
  std::map<std::string, double> diag_;
};

// The seed 004 detector, stable id "ipt". Reads DetectorInput::frame's
// odomPose and the ground model's camera; where there is no usable pair (first
// frame, stopped robot, no odometry, no camera) the evidence is 0 everywhere
// and diagnostics["no_pair"] = 1 with the reason.
class IptDetector final : public Detector {
 public:
  std::string name() const override { return "ipt"; }
  void detect(const DetectorInput& in, Evidence& out) override;
  void reset() override;
  static std::vector<ParamSpec> params();

  const IptFeatureChain& chain() const { return chain_; }
  // Per classified feature of the last frame: its floor point in the current
  // robot frame (for drawing on a floor map; seed 004 eq. 1 needs these and
  // the contacts), NaN where the feature's ray misses the floor.
  const std::vector<FloorPoint>& featureFloorRobot() const { return featureFloor_; }
  // Each contact's floor point in the current robot frame (NaN where none).
  const std::vector<FloorPoint>& contactFloorRobot() const { return contactFloorRobot_; }

 private:
  IptFeatureChain chain_;
  std::vector<FloorPoint> featureFloor_, contactFloorRobot_;
};

}  // namespace sightline::features
