// The connected-floor check's verdicts beyond the reached floor (issue 8, real
// frames): floor cut off where it meets the edge of the view is undecided, not
// obstacle, unless a line parts it from the floor; the ramp's in-between
// evidence on an upright surface is obstacle.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "scene.hpp"
#include "sightline/perception/detectors.hpp"

using namespace sightline;
using namespace sightline::test;

namespace {

const cv::Scalar kFloor{150, 160, 170};
const cv::Scalar kDark{50, 50, 55};

struct ColourCase : DetectorHarness {
  using DetectorHarness::DetectorHarness;
  Evidence detect(const cv::Mat& img) {
    ColourDetector d;  // a fresh detector: a single frame, learned from its own safe region
    return run(d, img);
  }
};

// The share of r whose evidence is v (within float rounding).
double shareAt(const cv::Mat1f& e, const cv::Rect& r, float v) {
  return static_cast<double>(cv::countNonZero(cv::abs(e(r) - v) < 1e-4f)) / r.area();
}

// A camera at a person's height, as the real RGB-D frames were taken: the
// bottom rows see the floor 1.4 m away, where an edge line outlasts the
// narrow-run filter (1.5 cm is 3 pixels there).
CameraModel headHeightCamera() {
  Mount m;
  m.height_m = 1.1;
  m.pitch_deg = 15;
  return CameraModel::withFov(320, 240, 60.0, m);
}

}  // namespace

// The floor left of a chair whose seat and leg cut it off in the image, the
// leg standing on the bottom edge: it runs round the leg below the view, so the
// check does not call it obstacle (0.5: the fusion's other detectors decide).
TEST(ColourViewEdge, floorBesideALegOnTheBottomEdge_isUndecided) {
  ColourCase t;
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 11);
  img(cv::Rect(0, 100, 80, 30)).setTo(kDark);    // the seat
  img(cv::Rect(24, 130, 40, 110)).setTo(kDark);  // the leg, down to the bottom row
  const cv::Rect beside(2, 134, 18, 102);         // the floor between the leg and the left edge
  const Evidence e = t.detect(img);
  EXPECT_GT(shareAt(e.map, beside, 0.5f), 0.95);
  EXPECT_GT(e.diagnostics.at("floor_at_view_edge_px"), 0.9 * beside.area());
  EXPECT_LT(obstacleFraction(e.map, cv::Rect(80, 140, 200, 60)), 0.02);  // the reached floor
}

// Floor between obstacles that leaves the view at its side runs on beside it
// (the floor between two table legs and their shadows): undecided too.
TEST(ColourViewEdge, floorLeavingTheViewAtItsSide_isUndecided) {
  ColourCase t;
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 12);
  img(cv::Rect(0, 60, 120, 30)).setTo(kDark);
  img(cv::Rect(0, 150, 120, 30)).setTo(kDark);
  img(cv::Rect(80, 90, 40, 60)).setTo(kDark);
  const cv::Rect pocket(2, 94, 74, 52);  // open only toward the left edge
  const Evidence e = t.detect(img);
  EXPECT_GT(shareAt(e.map, pocket, 0.5f), 0.95);
}

// A floor-coloured face in the bottom corner just across a line from the
// reached floor (the crease of a panel beside the camera) is another surface
// meeting the floor there: still cut off, evidence 1, although it meets the
// view's edge.
TEST(ColourViewEdge, faceAcrossALineFromTheFloor_staysObstacle) {
  ColourCase t(headHeightCamera());
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 13);
  img(cv::Rect(290, 120, 30, 30)).setTo(kDark);  // the panel's darker upper part
  img(cv::Rect(290, 150, 4, 90)).setTo(kDark);   // the crease: 4 pixels
  const cv::Rect face(298, 154, 20, 84);
  const Evidence e = t.detect(img);
  EXPECT_GT(shareAt(e.map, face, 1.0f), 0.95);
  // The same face beyond a leg 40 pixels wide is floor the view cuts off.
  img(cv::Rect(250, 150, 44, 90)).setTo(kDark);
  img(cv::Rect(250, 120, 70, 30)).setTo(kDark);
  EXPECT_GT(shareAt(t.detect(img).map, face, 0.5f), 0.95);
}

// A door of a colour near the floor's (the ramp's upper half: the fusion
// would read it as floor) rising to the horizon is obstacle, evidence 1, away
// from its edge with the floor; a stain of the same colour on the floor keeps
// its in-between evidence.
TEST(ColourUpright, floorTonedDoorRisingToTheHorizon_isObstacle_aStainOfItsColourIsNot) {
  ColourCase t;
  t.p.set("colour.wall_lines", 0);  // not the door's base line: its colour alone
  cv::Mat img = floorImage(320, 240, kFloor, 2.0, 14);
  const cv::Scalar near{kFloor[0] + 28, kFloor[1] + 28, kFloor[2] + 28};  // D ~ 1.2 t: evidence ~ 0.7
  img(cv::Rect(120, 0, 80, 150)).setTo(near);
  img(cv::Rect(230, 150, 50, 30)).setTo(near);
  const cv::Rect door(130, 0, 60, 140), stain(234, 154, 42, 22);
  const Evidence e = t.detect(img);
  EXPECT_GT(shareAt(e.map, door, 1.0f), 0.95);
  EXPECT_GT(e.diagnostics.at("upright_ambiguous_px"), 0.9 * door.area());
  const cv::Mat1b between = (e.map(stain) > 0.5f) & (e.map(stain) < 0.99f);
  EXPECT_GT(cv::countNonZero(between), 0.9 * stain.area());
}
