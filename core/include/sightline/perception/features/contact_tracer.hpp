#pragma once
// Obstacle profiles and floor contacts (seed 004 sec. 3.1): the edge map of
// the current frame is searched in a window around every obstacle feature
// (taller than wide, sec. 4, to bridge gaps in vertical borders), and the edge
// found is followed downwards until it ends or reaches a floor feature; that
// lowest point is where the obstacle rests on the floor.
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/perception/features/ipt.hpp"

namespace sightline::features {

struct ContactParams {
  double cannyLow = 20, cannyHigh = 60;   // hysteresis thresholds after a 5x5 Gaussian
  int windowHalfW_px = 5;   // search window around an obstacle feature: (2w+1) x (2h+1)
  int windowHalfH_px = 12;
  int gapRows = 4;          // rows an edge may skip while it is followed down
  int floorStop_px = 0;     // the trace stops within this distance of a floor feature (0 = never)
  double floorStopFraction = 0.5;  // ... whose disagreement is below this fraction of its threshold
  int bandHalf_px = 6;      // evidence: half-width of the column band of a contact
  int floorSupport_px = 10; // evidence: radius of floor support around a floor feature
  bool aboveIsObstacle = true;  // features whose ray misses the floor count as obstacle
  bool requireEdge = true;      // an obstacle feature with no edge in its window gives no contact
};

struct Contact {
  cv::Point featurePx;  // the obstacle feature the trace started from
  cv::Point contactPx;  // lowest point reached: the obstacle's floor contact
  bool traced = false;  // false: no edge near the feature, the feature itself is used
  bool stoppedAtFloorFeature = false;
};

// Evidence labels, per pixel.
enum : uchar { kLabelNeutral = 0, kLabelFloor = 1, kLabelObstacle = 2 };

class ContactTracer {
 public:
  // Edge map of `gray` and one contact per obstacle feature (and per Above
  // feature when aboveIsObstacle) — only those with an edge in their window
  // when requireEdge. `contacts` is overwritten.
  void trace(const cv::Mat& gray, const std::vector<ClassifiedFeature>& features, const ContactParams& p,
             std::vector<Contact>& contacts);
  // Evidence from the last trace: labels (neutral / floor / obstacle: the
  // column band above each contact is obstacle, discs around floor features
  // are floor) and the map, 1 on obstacle and 0 elsewhere.
  void evidence(const std::vector<ClassifiedFeature>& features, const std::vector<Contact>& contacts,
                const ContactParams& p, cv::Mat1f& map, cv::Mat1b& labels);
  const cv::Mat1b& edges() const { return edges_; }

 private:
  Contact traceOne(const cv::Point& start, const ContactParams& p) const;
  cv::Mat1b blurred_, edges_, floorMask_;
};

}  // namespace sightline::features
