// `sightline-cli report`, the real data beyond the three RGB-D frames: the
// hand-labelled robot corridor frame (gmrpd-corridor) and the five-frame real
// sequence with camera poses (nyu-raw-sequence), on which the two-frame
// detectors and the geometric verification get a pair. See PROVENANCE.md of
// the real-data folder.
#include <cmath>
#include <fstream>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include "report_steps.hpp"
#include "sightline/eval/depth_labels.hpp"
#include "sightline/geometry/floor_mask.hpp"
#include "sightline/pipeline/pipeline.hpp"

namespace sightline::report_detail {
namespace {

std::vector<double> columnRanges(const std::vector<FloorContact>& contacts, int width) {
  std::vector<double> r(width, NAN);
  for (const auto& c : contacts)
    if (c.hit && c.column >= 0 && c.column < width) r[c.column] = c.range_m();
  return r;
}

cv::Mat1b unscored(const GroundModel& g, double maxRange_m, const cv::Mat1b& valid) {
  cv::Mat1b scored = floorVisibleMask(g, maxRange_m);
  if (!valid.empty()) scored.setTo(0, valid == 0);
  cv::Mat1b out;
  cv::bitwise_not(scored, out);
  return out;
}

// Millimetre depth (0 = invalid) -> metres.
cv::Mat1f millimetres(const cv::Mat& raw16) {
  cv::Mat1f d;
  raw16.convertTo(d, CV_32F, 0.001);
  d.setTo(0, d > 12.0f);
  return d;
}

// A two-frame configuration on a hand-held sequence: its baselines (hundreds of
// mm) and turns are far outside seed 002's 50-100 mm, 5 deg band.
ParamValues widened(const ParamValues& p) {
  ParamValues out = p;
  for (const char* d : {"warp_subtract", "region_disparity", "geometry", "ipt"}) {
    const std::string k = d;
    if (out.table()->find(k + ".max_baseline_mm")) out.set(k + ".max_baseline_mm", 1000);
    if (out.table()->find(k + ".max_heading_deg")) out.set(k + ".max_heading_deg", 45);
    if (out.table()->find(k + ".max_age_s")) out.set(k + ".max_age_s", 30);
  }
  return out;
}

ScoreRow scoreRow(const std::string& dataset, const DetectorConfig& c, const EvalCounts& counts, double ms) {
  ScoreRow row;
  row.dataset = dataset;
  row.config = c.name;
  row.single = c.single;
  row.counts = counts;
  row.summary = summarize(counts);
  row.medianTotal_ms = ms;
  return row;
}

}  // namespace

RealExtraResult evaluateGmrpd(const std::string& dir, const std::vector<DetectorConfig>& configs,
                              const EvalOptions& eopt) {
  RealExtraResult out;
  out.name = "gmrpd-corridor";
  const cv::Mat colour = cv::imread(dir + "/sample1_rgb.png", cv::IMREAD_COLOR);
  const cv::Mat hand = cv::imread(dir + "/sample1_label.png", cv::IMREAD_GRAYSCALE);
  std::string err;
  const cv::Mat raw = readDepth16(dir + "/sample1_depth_u16.png", err);
  if (colour.empty() || hand.empty() || raw.empty() || hand.size() != colour.size() || raw.size() != colour.size()) {
    out.error = "cannot read sample1_rgb.png, sample1_label.png and sample1_depth_u16.png of one size" +
                (err.empty() ? std::string() : ": " + err);
    return out;
  }
  // Intrinsics are not published: fx = fy = 925 px (PROVENANCE.md); the mount from the depth's floor plane.
  DepthLabelOptions o;
  o.fx = o.fy = 925;
  o.cx = (colour.cols - 1) / 2.0;
  o.cy = (colour.rows - 1) / 2.0;
  const DepthLabels dl = deriveFloorLabels(millimetres(raw), o);
  if (!dl.ok) {
    out.error = "no floor plane in the depth: " + dl.error;
    return out;
  }
  cv::Mat1b gt = hand != 1, bottle = hand == 2;  // hand label: 0 not drivable, 1 floor, 2 obstacle on the floor
  Frame f;
  f.image = colour;
  f.name = out.name;
  out.tiles.emplace_back("input (gmrpd-corridor)", colour);
  cv::Mat1b grey;
  out.note = "Camera " + fmt("%.2f m", dl.camera.mount.height_m) + " high, " + fmt("%.1f°", dl.camera.mount.pitch_deg) +
             " down (floor plane of the depth, fx = 925 px assumed). Bottle (hand label 2, " +
             std::to_string(cv::countNonZero(bottle)) + " px) called obstacle:";
  for (const auto& c : configs) {
    Pipeline pipeline(dl.camera);
    if (grey.empty()) grey = unscored(pipeline.ground(), eopt.maskMaxRange_m, cv::Mat1b());
    std::string perr;
    const FrameResultPtr r = pipeline.process(f, c.params, &perr);
    if (!r) {
      out.error = perr;
      return out;
    }
    out.rows.push_back(scoreRow(out.name, c,
                                evaluateFrame(r->seg.obstacleMask, gt, columnRanges(r->seg.contacts, colour.cols),
                                              pipeline.ground(), eopt),
                                r->timing("total")));
    cv::Mat1b hit;
    cv::bitwise_and(r->seg.obstacleMask, bottle, hit);
    out.note += " " + c.name + " " + fmt("%.0f %%", 100.0 * cv::countNonZero(hit) / std::max(1, cv::countNonZero(bottle))) +
                (&c == &configs.back() ? "." : ",");
    out.tiles.emplace_back(c.name, maskOverlay(colour, r->seg.obstacleMask, grey));
  }
  out.tiles.emplace_back("hand label", maskOverlay(colour, gt, grey));
  return out;
}

namespace {

struct NyuSequence {
  CameraModel cam;
  std::vector<cv::Mat> images;
  std::vector<DepthLabels> labels;
  std::vector<Pose2D> robot;
};

// Frames, depth-derived labels (each frame's own plane) and planar robot poses:
// the camera centre projected on frame 1's floor plane, heading = the optical
// axis on the floor; the mount from frame 1's plane.
std::string loadNyu(const std::string& dir, NyuSequence& s) {
  std::ifstream pf(dir + "/pose.txt");
  if (!pf) return "cannot read '" + dir + "/pose.txt'";
  DepthLabelOptions o;
  o.fx = 518.0, o.fy = 519.0, o.cx = 325.5, o.cy = 253.5;  // intrinsics.txt
  std::vector<Eigen::Matrix3d> rot;
  std::vector<Eigen::Vector3d> centre;
  for (int i = 1; i <= 5; ++i) {
    double tx, ty, tz, qx, qy, qz, qw;
    if (!(pf >> tx >> ty >> tz >> qx >> qy >> qz >> qw)) return "pose.txt: fewer than 5 poses";
    rot.push_back(Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix());
    centre.emplace_back(tx, ty, tz);
    s.images.push_back(cv::imread(dir + "/color/" + std::to_string(i) + ".png", cv::IMREAD_COLOR));
    std::string err;
    const cv::Mat raw = readDepth16(dir + "/depth/" + std::to_string(i) + ".pgm", err);
    if (s.images.back().empty() || raw.empty()) return "cannot read colour or depth image " + std::to_string(i);
    s.labels.push_back(deriveFloorLabels(millimetres(raw), o));
    if (!s.labels.back().ok) return "frame " + std::to_string(i) + ": " + s.labels.back().error;
  }
  s.cam = s.labels[0].camera;
  // Frame 1's plane in the world: normal n (toward the camera), a point on it.
  const Plane& pl = s.labels[0].plane;
  const Eigen::Vector3d n = rot[0] * pl.n, p0 = centre[0] + rot[0] * (-pl.d * pl.n);
  const Eigen::Vector3d f0 = rot[0] * Eigen::Vector3d(0, 0, 1);
  const Eigen::Vector3d e1 = (f0 - n * n.dot(f0)).normalized(), e2 = n.cross(e1);
  for (size_t i = 0; i < rot.size(); ++i) {
    const Eigen::Vector3d f = rot[i] * Eigen::Vector3d(0, 0, 1);
    s.robot.push_back({e1.dot(centre[i] - p0), e2.dot(centre[i] - p0), std::atan2(e2.dot(f), e1.dot(f))});
  }
  return {};
}

}  // namespace

RealExtraResult evaluateNyuSequence(const std::string& dir, const std::vector<DetectorConfig>& configs,
                                    const EvalOptions& eopt) {
  RealExtraResult out;
  out.name = "nyu-raw-sequence";
  NyuSequence s;
  out.error = loadNyu(dir, s);
  if (!out.error.empty()) return out;
  const int last = static_cast<int>(s.images.size()) - 1;
  out.tiles.emplace_back("input (frame 5)", s.images[last]);
  out.note = "Camera " + fmt("%.2f m", s.cam.mount.height_m) + " high, " + fmt("%.1f°", s.cam.mount.pitch_deg) +
             " down (frame 1's floor plane). Frames with a two-frame pair:";
  cv::Mat1b grey;
  for (const auto& c : configs) {
    const ParamValues params = widened(c.params);
    Pipeline pipeline(s.cam);
    if (grey.empty()) grey = unscored(pipeline.ground(), eopt.maskMaxRange_m, s.labels[last].valid);
    EvalCounts counts;
    std::vector<double> ms;
    int paired = 0;
    cv::Mat1b lastMask;
    for (int i = 0; i <= last; ++i) {
      Frame f;
      f.image = s.images[i];
      f.seq = static_cast<std::uint64_t>(i);
      f.t_s = 0.5 * i;
      f.odomPose = s.robot[i];
      std::string perr;
      const FrameResultPtr r = pipeline.process(f, params, &perr);
      if (!r) {
        out.error = perr;
        return out;
      }
      bool pair = r->seg.geometry.count("ran") && r->seg.geometry.at("ran") > 0;
      for (const auto& [name, ev] : r->seg.evidence)
        pair = pair || (ev.diagnostics.count("pair_status") && ev.diagnostics.at("pair_status") == 0);
      paired += pair;
      if (i == 0) continue;  // frame 1 never has a pair: scored from frame 2 on
      counts.add(evaluateFrame(r->seg.obstacleMask, contactLabel(s.labels[i].label, s.labels[i].valid),
                               columnRanges(r->seg.contacts, s.cam.width), pipeline.ground(), eopt,
                               s.labels[i].valid));
      ms.push_back(r->timing("total"));
      if (i == last) lastMask = r->seg.obstacleMask.clone();
    }
    out.rows.push_back(scoreRow(out.name, c, counts, ms.empty() ? NAN : ms[ms.size() / 2]));
    out.note += " " + c.name + " " + std::to_string(paired) + (&c == &configs.back() ? "." : ",");
    out.tiles.emplace_back(c.name, maskOverlay(s.images[last], lastMask, grey));
  }
  out.tiles.emplace_back("depth-derived labels", maskOverlay(s.images[last], s.labels[last].label, grey));
  return out;
}

}  // namespace sightline::report_detail
