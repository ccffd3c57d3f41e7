// Seed 004 on rendered moving sequences: floor features (grout, carpet,
// painted shadow) are floor, box features (also a floor-coloured box) are
// obstacle, and a box's contact is traced to its floor boundary.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "seed004_scene.hpp"

using namespace sightline;
using namespace sightline::features;
using namespace sightline::test004;

namespace {

struct Tally {
  int floorTruth = 0, floorAsFloor = 0;
  int obstTruth = 0, obstAsObst = 0;  // elevated enough for the IPT to see (see below)
  int lowObst = 0;
};

// Obstacle features high enough that the pair's baseline b moves their floor
// points apart by more than 2 beta (b h / (H - h) > 2 beta, seed 004 sec. 2);
// lower ones are legitimately floor-like and are not counted.
Tally tally(const DetectorRun& r, const SeqFrame& last, const CameraModel& cam) {
  Tally t;
  const double H = cam.mount.height_m, b = r.det.chain().pairBaseline_m();
  const double hMin = 2 * 0.02 * H / (b + 2 * 0.02);
  for (const ClassifiedFeature& f : r.det.chain().features()) {
    if (f.cls == FeatureClass::Rejected || f.cls == FeatureClass::Far) continue;
    const int truth = truthAt(last.render, f.curPx);
    if (truth == 0) {
      ++t.floorTruth;
      t.floorAsFloor += f.cls == FeatureClass::Floor;
      if (getenv("SEED004_DEBUG") && f.cls != FeatureClass::Floor)
        std::printf("  floor miss %s at (%.0f,%.0f) ref (%.1f,%.1f) d=%.3f thr=%.3f range %.2f\n", featureClassName(f.cls),
                    f.curPx.x, f.curPx.y, f.refPx.x, f.refPx.y, f.disagreement_m, f.threshold_m, f.floorCur.norm());
    } else if (truth == 1) {
      if (heightAt(last.render, cam, f.curPx) < hMin) {
        ++t.lowObst;
        continue;
      }
      ++t.obstTruth;
      t.obstAsObst += f.cls == FeatureClass::Obstacle || f.cls == FeatureClass::Above;
    }
  }
  if (getenv("SEED004_DEBUG"))
    for (const auto& [k, v] : r.det.chain().diagnostics()) std::printf("  %s = %g\n", k.c_str(), v);
  std::printf("[seed004] floor %d/%d as floor, obstacle %d/%d as obstacle (+%d low), pair %d frames %.3f m\n",
              t.floorAsFloor, t.floorTruth, t.obstAsObst, t.obstTruth, t.lowObst, r.det.chain().pairAge(),
              r.det.chain().pairBaseline_m());
  return t;
}

sim::World floorWorld(sim::FloorTexture tex) {
  sim::World w;
  w.floor.texture = tex;
  w.light.shadows = true;
  return w;
}

// A dark shadow-like quadrilateral painted on the floor (fixed in the world),
// drawn into every frame where the floor is visible.
void paintShadow(SeqFrame& f, const CameraModel& cam) {
  const std::vector<Eigen::Vector2d> quad = {{0.9, -0.35}, {1.3, -0.35}, {1.3, 0.05}, {0.9, 0.05}};
  std::vector<cv::Point> poly;
  for (const auto& q : quad) {
    const auto px = cam.projectRobot({q.x() - f.truePose.x_m, q.y(), 0.0});
    if (!px) return;
    poly.emplace_back(cvRound(px->x()), cvRound(px->y()));
  }
  cv::Mat mask = cv::Mat::zeros(f.render.image.size(), CV_8UC1);
  cv::fillConvexPoly(mask, poly, cv::Scalar(255));
  cv::Mat dark;
  f.render.image.convertTo(dark, -1, 0.45);
  dark.copyTo(f.render.image, mask);
}

}  // namespace

TEST(Seed004Scenes, groutFloorWithPaintedShadow_featuresAreFloor_noObstacleEvidence) {
  const CameraModel cam = sim::defaultSimCamera();
  const auto seq = renderDrive(floorWorld(sim::FloorTexture::Tiles), cam, 7, 0.012, 0.0015, 0.001, 11,
                               [&](SeqFrame& f) { paintShadow(f, cam); });
  DetectorRun r;
  r.run(seq, cam);
  ASSERT_TRUE(r.det.chain().hasPair());
  const Tally t = tally(r, seq.back(), cam);
  ASSERT_GT(t.floorTruth, 30);
  EXPECT_GE(t.floorAsFloor, t.floorTruth * 95 / 100);
  // Evidence over the floor within 1.5 m stays (almost) clear.
  AnalyticGroundModel g(cam);
  int near = 0, flagged = 0;
  for (int v = 0; v < cam.height; v += 4)
    for (int u = 0; u < cam.width; u += 4)
      if (g.seesFloor(u, v) && g.floorAtPixel(u, v).range_m() < 1.5) {
        ++near;
        flagged += r.ev.map(v, u) > 0.5f;
      }
  EXPECT_LT(flagged, near / 50) << flagged << " of " << near;
}

TEST(Seed004Scenes, patternedCarpet_featuresAreFloor) {
  const CameraModel cam = sim::defaultSimCamera();
  const auto seq = renderDrive(floorWorld(sim::FloorTexture::Pattern), cam, 7, 0.012, 0.0015, 0.001, 12);
  DetectorRun r;
  r.run(seq, cam);
  const Tally t = tally(r, seq.back(), cam);
  ASSERT_GT(t.floorTruth, 50);
  EXPECT_GE(t.floorAsFloor, t.floorTruth * 95 / 100);
}

TEST(Seed004Scenes, boxes_includingFloorColoured_featuresAreObstacle_contactsNearTrueBase) {
  const CameraModel cam = sim::defaultSimCamera();
  sim::World w = floorWorld(sim::FloorTexture::Tiles);
  w.boxes.push_back({{1.0, 0.25}, 0.25, 0.25, 0.30, 0.0, {0.2f, 0.4f, 0.8f}});
  w.boxes.push_back({{1.1, -0.30}, 0.25, 0.25, 0.30, 0.3, w.floor.colour});  // camouflage
  const auto seq = renderDrive(w, cam, 7, 0.012, 0.0015, 0.001, 13);
  DetectorRun r;
  r.run(seq, cam);
  ASSERT_TRUE(r.det.chain().hasPair());
  const Tally t = tally(r, seq.back(), cam);
  dumpDebug("boxes", seq.back().render.image, r.det.chain());
  ASSERT_GE(t.obstTruth, 6);
  EXPECT_GE(t.obstAsObst, t.obstTruth * 90 / 100);
  // Per box: obstacle features on it, and the traced contacts' rows against
  // the lowest box pixel of the contact's column.
  const auto& last = seq.back().render;
  for (int id : {1, 2}) {
    int onBox = 0, traced = 0, good = 0;
    for (const ClassifiedFeature& f : r.det.chain().features()) {
      const cv::Point p(cvRound(f.curPx.x), cvRound(f.curPx.y));
      onBox += last.objectId(p) == id && (f.cls == FeatureClass::Obstacle || f.cls == FeatureClass::Above);
    }
    for (const Contact& c : r.det.chain().contacts()) {
      if (last.objectId(c.featurePx) != id || !c.traced) continue;
      int base = -1;
      for (int v = last.objectId.rows - 1; v >= 0 && base < 0; --v)
        if (last.objectId(v, c.contactPx.x) == id) base = v;
      if (base < 0) continue;
      ++traced;
      good += std::abs(c.contactPx.y - base) <= 4;
      if (getenv("SEED004_DEBUG"))
        std::printf("  box %d contact from (%d,%d) at (%d,%d) base row %d\n", id, c.featurePx.x, c.featurePx.y,
                    c.contactPx.x, c.contactPx.y, base);
    }
    std::printf("[seed004] box %d: %d obstacle features, traced contacts within 4 rows %d/%d\n", id, onBox, good,
                traced);
    EXPECT_GE(onBox, 3) << "box " << id;
    ASSERT_GT(traced, 0) << "box " << id;
    EXPECT_GE(good, 1) << "box " << id;
    EXPECT_GE(good, traced / 2) << "box " << id;
  }
}
