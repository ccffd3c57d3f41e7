#include "sightline/eval/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sightline/common/stats.hpp"
#include "sightline/geometry/floor_mask.hpp"
#include "sightline/geometry/four_spot.hpp"
#include "sightline/perception/segmenter.hpp"
#include "sightline/pipeline/frame_source.hpp"

namespace fs = std::filesystem;

namespace sightline {
void EvalCounts::add(const EvalCounts& o) {
  floorInter += o.floorInter;
  floorUnion += o.floorUnion;
  gtObstacle += o.gtObstacle;
  obstacleCalledFloor += o.obstacleCalledFloor;
  gtFloor += o.gtFloor;
  floorCalledObstacle += o.floorCalledObstacle;
  rangeAbs_m.insert(rangeAbs_m.end(), o.rangeAbs_m.begin(), o.rangeAbs_m.end());
  rangeRel.insert(rangeRel.end(), o.rangeRel.begin(), o.rangeRel.end());
  positionRel.insert(positionRel.end(), o.positionRel.begin(), o.positionRel.end());
  gtContacts += o.gtContacts;
  matchedContacts += o.matchedContacts;
  frames += o.frames;
}

EvalSummary summarize(const EvalCounts& c) {
  EvalSummary s;
  s.frames = c.frames;
  s.floorIoU = c.floorUnion ? double(c.floorInter) / c.floorUnion : NAN;
  s.obstacleCalledFloorRate = c.gtObstacle ? double(c.obstacleCalledFloor) / c.gtObstacle : NAN;
  s.floorCalledObstacleRate = c.gtFloor ? double(c.floorCalledObstacle) / c.gtFloor : NAN;
  s.contacts = static_cast<long long>(c.rangeAbs_m.size());
  s.contactRecall = c.gtContacts ? double(c.matchedContacts) / c.gtContacts : NAN;
  s.medianAbs_m = quantile(c.rangeAbs_m, 0.5);
  s.p90Abs_m = quantile(c.rangeAbs_m, 0.9);
  s.medianRel = quantile(c.rangeRel, 0.5);
  s.p90Rel = quantile(c.rangeRel, 0.9);
  if (!c.rangeAbs_m.empty()) {
    s.liEq23Median_cm = 100 * s.medianAbs_m;
    s.liEq23P90_cm = 100 * s.p90Abs_m;
  }
  if (!c.positionRel.empty()) {
    s.liEq24Median = quantile(c.positionRel, 0.5);
    s.liEq24P90 = quantile(c.positionRel, 0.9);
    s.liEq24Under5 = static_cast<double>(std::count_if(c.positionRel.begin(), c.positionRel.end(),
                                                       [](double e) { return e < 0.05; })) /
                     static_cast<double>(c.positionRel.size());
  }
  return s;
}

namespace {
// The floor point of `column` whose range is nearest `range_m`: where the
// predicted contact of that column lies (contacts are table lookups of the
// same ground model), for Li's eq 24. Below the horizon a column's range
// grows upwards, so the walk from the true contact's row goes one way.
std::optional<Eigen::Vector2d> floorPointAtRange(const GroundModel& g, int column, int startRow, double range_m) {
  const int top = g.horizonRow()[column];
  int v = std::clamp(startRow, top, g.height() - 1);
  if (top >= g.height() || !std::isfinite(g.rangeAtPixel(column, v))) return std::nullopt;
  const int step = g.rangeAtPixel(column, v) < range_m ? -1 : 1;
  while (v + step >= top && v + step < g.height()) {
    const double here = g.rangeAtPixel(column, v), next = g.rangeAtPixel(column, v + step);
    if (!std::isfinite(next) || std::abs(next - range_m) >= std::abs(here - range_m)) break;
    v += step;
  }
  const FloorPoint p = g.floorAtPixel(column, v);
  return Eigen::Vector2d(p.x_m, p.y_m);
}
}  // namespace

EvalCounts evaluateFrame(const cv::Mat& pred, const cv::Mat& gt, const std::vector<double>& predRanges,
                         const GroundModel& g, const EvalOptions& opt, const cv::Mat& scored) {
  EvalCounts c;
  c.frames = 1;
  const cv::Mat1b region = floorVisibleMask(g, opt.maskMaxRange_m);
  for (int v = 0; v < gt.rows; ++v) {
    const uchar* pp = pred.ptr<uchar>(v);
    const uchar* gp = gt.ptr<uchar>(v);
    const uchar* rp = region.ptr<uchar>(v);
    const uchar* sp = scored.empty() ? nullptr : scored.ptr<uchar>(v);
    for (int u = 0; u < gt.cols; ++u) {
      if (!rp[u] || (sp && !sp[u])) continue;
      const bool pf = pp[u] < 128, gf = gp[u] < 128;
      c.floorInter += pf && gf;
      c.floorUnion += pf || gf;
      if (!gf) {
        ++c.gtObstacle;
        c.obstacleCalledFloor += pf;
      } else {
        ++c.gtFloor;
        c.floorCalledObstacle += !pf;
      }
    }
  }
  const cv::Mat1b gtMask = gt;
  const auto truth = extractContacts(gtMask, g, opt.contactMaxRange_m);
  for (const auto& t : truth) {
    if (!t.hit) continue;
    ++c.gtContacts;
    if (t.column < 0 || t.column >= static_cast<int>(predRanges.size())) continue;
    const double p = predRanges[t.column];
    if (!std::isfinite(p)) continue;
    ++c.matchedContacts;
    const double tr = t.range_m();
    c.rangeAbs_m.push_back(std::abs(p - tr));
    c.rangeRel.push_back(std::abs(p - tr) / std::max(tr, 1e-6));
    if (const auto m = floorPointAtRange(g, t.column, t.row, p))
      c.positionRel.push_back(liRelativeError(*m, {t.point.x_m, t.point.y_m}));
  }
  return c;
}

EvalSummary evaluateFolders(const std::string& predDir, const std::string& gtDir, const EvalOptions& opt,
                            std::string& error) {
  error.clear();
  const auto cam = readCameraFile(gtDir + "/camera.yaml");
  if (!cam.camera) {
    error = cam.error;
    return {};
  }
  AnalyticGroundModel g(*cam.camera);
  // contacts.csv: frame,image,column,row,x_m,y_m,range_m,bearing_rad
  std::map<std::string, std::vector<double>> ranges;
  {
    std::ifstream in(predDir + "/contacts.csv");
    if (!in) {
      error = "cannot open '" + predDir + "/contacts.csv'";
      return {};
    }
    std::string line;
    std::getline(in, line);
    if (line.rfind("frame,image,column,row,x_m,y_m,range_m,bearing_rad", 0) != 0) {
      error = "'" + predDir + "/contacts.csv' does not start with the contacts header";
      return {};
    }
    int lineNo = 1;
    while (std::getline(in, line)) {
      ++lineNo;
      if (line.empty()) continue;
      std::stringstream ss(line);
      std::string cell[8];
      int n = 0;
      while (n < 8 && std::getline(ss, cell[n], ',')) ++n;
      try {
        if (n < 8) throw std::invalid_argument("short");
        const int col = std::stoi(cell[2]);
        const double r = std::stod(cell[6]);
        auto& v = ranges[cell[1]];
        if (v.empty()) v.assign(g.width(), NAN);
        if (col >= 0 && col < g.width()) v[col] = r;
      } catch (const std::exception&) {
        error = predDir + "/contacts.csv line " + std::to_string(lineNo) + " is malformed";
        return {};
      }
    }
  }
  EvalCounts total;
  const auto gtFiles = listImageFiles(gtDir + "/gt_masks");
  if (gtFiles.empty()) {
    error = "no ground-truth masks in '" + gtDir + "/gt_masks'";
    return {};
  }
  for (const auto& gf : gtFiles) {
    const std::string stem = fs::path(gf).stem().string();
    const std::string pf = predDir + "/masks/" + stem + ".png";
    cv::Mat gt = cv::imread(gf, cv::IMREAD_GRAYSCALE);
    cv::Mat pred = cv::imread(pf, cv::IMREAD_GRAYSCALE);
    if (gt.empty() || pred.empty()) {
      error = "missing or unreadable mask for frame '" + stem + "' (" + (gt.empty() ? gf : pf) + ")";
      return {};
    }
    if (gt.size() != pred.size() || gt.cols != g.width() || gt.rows != g.height()) {
      error = "mask size mismatch for frame '" + stem + "'";
      return {};
    }
    auto it = ranges.find(stem);
    const std::vector<double> none(g.width(), NAN);
    total.add(evaluateFrame(pred, gt, it == ranges.end() ? none : it->second, g, opt));
  }
  return summarize(total);
}

std::string summaryToJson(const EvalSummary& s) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j{{"frames", s.frames},
                   {"floor_iou", num(s.floorIoU)},
                   {"obstacle_called_floor_rate", num(s.obstacleCalledFloorRate)},
                   {"floor_called_obstacle_rate", num(s.floorCalledObstacleRate)},
                   {"contacts", s.contacts},
                   {"contact_recall", num(s.contactRecall)},
                   {"range_abs_median_m", num(s.medianAbs_m)},
                   {"range_abs_p90_m", num(s.p90Abs_m)},
                   {"range_rel_median", num(s.medianRel)},
                   {"range_rel_p90", num(s.p90Rel)},
                   {"li_eq23_median_cm", num(s.liEq23Median_cm)},
                   {"li_eq23_p90_cm", num(s.liEq23P90_cm)},
                   {"li_eq24_median", num(s.liEq24Median)},
                   {"li_eq24_p90", num(s.liEq24P90)},
                   {"li_eq24_under_5pct", num(s.liEq24Under5)}};
  return j.dump(2);
}

}  // namespace sightline
