// `sightline-cli report`: renders, runs, scores and writes docs/evaluation.md.
#include "sightline/pipeline/report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/perception/segmenter.hpp"
#include "sightline/pipeline/depth_labels.hpp"
#include "sightline/pipeline/pipeline.hpp"
#include "sightline/pipeline/scripted_drive.hpp"
#include "sightline/sim/simulation.hpp"

namespace fs = std::filesystem;

namespace sightline {
namespace {

std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

const std::vector<std::string> kMainScenarios{"corridor", "office", "arena"};

bool isHardCase(const std::string& s) {
  return std::find(kMainScenarios.begin(), kMainScenarios.end(), s) == kMainScenarios.end();
}

// Why each hard case is hard, and for whom (seed 003 ch. 9.2 and the
// histogram-method papers it cites); the numbers beside it are measured.
std::string hardCaseNote(const std::string& s) {
  if (s == "shadows")
    return "Low, strong light casts long dark shadows on a plain floor. A shadow is a change of brightness, not of "
           "material: the RGB floor model calls it obstacle (Clarke fig. 9.5a) — the large *floor called obstacle* "
           "of the colour detector and of every fusion it dominates. The edge detector is not fooled by the soft "
           "inner part of a shadow, but a dark box standing in its own shadow has a weak base edge after eight "
           "blur passes, so its lowest edge is found up on the box or at the shadow's crisp far boundary, and much "
           "of the obstacle is called floor.";
  if (s == "camouflage")
    return "Two obstacles share the floor's albedo. In this renderer their faces are still shaded differently "
           "from the lit floor (a vertical face receives less of the overhead light), so the colour model separates "
           "them — a real camouflaged object with matching brightness would defeat it, as the wooden board did in "
           "Clarke fig. 9.5d. The edge detector is the one that fails here: the floor-coloured base gives no edge "
           "(its contact shadow is soft), so only the box's vertical sides produce edges and the middle columns "
           "are called floor.";
  if (s == "carpet")
    return "A strongly patterned carpet: every lattice line and dot is an edge, so the lowest-edge-per-column rule "
           "stops at the pattern right in front of the robot and calls the whole view obstacle (the edge "
           "detector's floor IoU collapses, and the column-median fusion follows it). The colour model learned "
           "from the bottom band holds both carpet colours and still calls parts of the lattice obstacle; the "
           "histogram of the reference area represents the two-colour floor best.";
  if (s == "table-legs")
    return "Thin black legs with strong contrast: every method that sees contrast finds them (Clarke fig. 9.6a); "
           "the differences are in the contact range of legs far away, where a leg is a few pixels wide.";
  if (s == "cable")
    return "A 1 cm high dark cable across the path. It is dark against a light floor, so colour and histogram "
           "find it exactly; the edge detector also finds it but fills everything above it (it cannot know the "
           "cable is low — which is the safe answer for a robot that cannot drive over it).";
  if (s == "wall-close")
    return "A low wall 13 cm in front of the camera fills the bottom band that the run-time colour model learns "
           "from, from the very first frame. The model is taught by the wall and calls the wall floor (the guard "
           "that keeps the old model when the safe region looks like obstacle needs an old model; there is "
           "none) — everything fails, and this is the most dangerous case in the report. A model learned offline "
           "from floor images (`sightline-cli learn-floor`, colour.adapt_rate = 0) is the remedy the issue asks "
           "for; it is not what the defaults do.";
  if (s == "dim")
    return "The corridor at 35 % brightness with more noise: the obstacles' colours move toward the floor's in "
           "absolute terms, so the colour model, whose threshold is on absolute differences, calls more obstacle "
           "pixels floor; Canny with fixed thresholds sees the noise and grout, so the edge detector floods.";
  return "";
}

// What each detector is, in one sentence of mechanism, for the per-detector summary.
std::string detectorNote(const std::string& d) {
  if (d == "colour")
    return "Clarke ch. 5: floor colour statistics learned from the bottom band at run time. Fails where the floor "
           "changes appearance without an obstacle (shadows, grout, patterned carpet) and where the safe region is "
           "not floor (wall-close).";
  if (d == "edge")
    return "Clarke ch. 6: lowest Canny edge per column, everything above it obstacle. Fails on any textured floor "
           "(grout, carpet, noise in dim light: it stops at the first floor edge) and on obstacles whose base has "
           "no contrast (camouflage, a box in its own shadow).";
  if (d == "temporal")
    return "Clarke ch. 7: frame difference. It sees only what moves in the image, so it misses most of every "
           "obstacle (its high floor IoU is that of a detector that says \"floor\" almost everywhere); useful only "
           "as a small weight in a fusion.";
  if (d == "histogram")
    return "Reference-area colour histogram (Ulrich & Nourbakhsh): robust to multi-coloured floors (carpet), but it "
           "inherits the safe-region assumption (wall-close) and calls shadows obstacle like the colour model.";
  if (d == "li")
    return "Li et al. image processing (seed 001): binarised at a fixed t = 128, so it finds only obstacles on the "
           "other side of 128 from the floor within the lower 3/5 of the image, and reports whole boxes; on most of "
           "these scenes it reports little or nothing (high obstacle-called-floor).";
  return "";
}

struct SimFrame {
  Frame frame;
  cv::Mat1b label;
};

// Renders `n` frames as `sightline-cli render` does (10 frames/s, scripted wander).
std::vector<SimFrame> renderScenario(const sim::Scenario& sc, int n) {
  sim::Simulation simulation(sc, 1);
  ScriptedDrive drive(sc);
  std::vector<SimFrame> out;
  const double dt = 0.1;
  for (int i = 0; i < n; ++i) {
    sim::RenderOutput gt;
    SimFrame f;
    f.frame = simulation.renderFrame(&gt);
    f.label = gt.label.clone();
    out.push_back(std::move(f));
    for (int k = 0; k < 10; ++k) {
      simulation.setCommand(drive.command(simulation.time_s(), simulation.truePose(), simulation.inCollision()));
      simulation.step(dt / 10);
    }
  }
  return out;
}

std::vector<double> rangesPerColumn(const std::vector<FloorContact>& contacts, int width) {
  std::vector<double> r(width, NAN);
  for (const auto& c : contacts)
    if (c.hit && c.column >= 0 && c.column < width) r[c.column] = c.range_m();
  return r;
}

// Pixels outside the scored region (above the horizon or beyond the range).
cv::Mat1b unscoredMask(const GroundModel& g, double maxRange_m, const cv::Mat& valid = cv::Mat()) {
  cv::Mat1b m(g.height(), g.width(), uchar(0));
  for (int v = 0; v < g.height(); ++v)
    for (int u = 0; u < g.width(); ++u) {
      bool scored = g.seesFloor(u, v) && g.floorAtPixel(u, v).range_m() <= maxRange_m;
      if (!valid.empty() && !valid.at<uchar>(v, u)) scored = false;
      m(v, u) = scored ? 0 : 255;
    }
  return m;
}

std::vector<ScoreRow> totals(const std::vector<ScoreRow>& rows, const std::vector<DetectorConfig>& configs,
                             const std::string& label) {
  std::vector<ScoreRow> t;
  for (const auto& c : configs) {
    ScoreRow r;
    r.dataset = label;
    r.config = c.name;
    r.single = c.single;
    std::vector<double> ms;
    for (const auto& x : rows)
      if (x.config == c.name) {
        r.counts.add(x.counts);
        ms.push_back(x.medianTotal_ms);
      }
    r.summary = summarize(r.counts);
    r.medianTotal_ms = median(ms);
    t.push_back(r);
  }
  return t;
}

const ScoreRow* bestSingle(const std::vector<ScoreRow>& rows) {
  const ScoreRow* best = nullptr;
  for (const auto& r : rows)
    if (r.single && std::isfinite(meanIoU(r.counts)) && (!best || meanIoU(r.counts) > meanIoU(best->counts)))
      best = &r;
  return best;
}
const ScoreRow* byName(const std::vector<ScoreRow>& rows, const std::string& name) {
  for (const auto& r : rows)
    if (r.config == name) return &r;
  return nullptr;
}

std::string headlineRow(const std::string& data, const ScoreRow* r, const std::string& tag) {
  if (!r) return "";
  std::ostringstream o;
  o << "| " << data << " | " << tag << r->config << " | " << fmt("%.3f", r->summary.floorIoU) << " | "
    << fmt("%.3f", obstacleIoU(r->counts)) << " | "
    << fmt("%.1f %%", 100 * r->summary.obstacleCalledFloorRate) << " | " << fmt("%.1f cm", 100 * r->summary.medianAbs_m)
    << " | " << fmt("%.1f %%", 100 * r->summary.medianRel) << " | " << fmt("%.1f cm", 100 * r->summary.p90Abs_m)
    << " |\n";
  return o.str();
}

// A sentence ranking the configs of one dataset.
std::string rankingSentence(const std::vector<ScoreRow>& rows) {
  const ScoreRow *bestIoU = nullptr, *worstIoU = nullptr, *safest = nullptr, *leastSafe = nullptr;
  for (const auto& r : rows) {
    const auto& s = r.summary;
    const double m = meanIoU(r.counts);
    if (std::isfinite(m)) {
      if (!bestIoU || m > meanIoU(bestIoU->counts)) bestIoU = &r;
      if (!worstIoU || m < meanIoU(worstIoU->counts)) worstIoU = &r;
    }
    if (std::isfinite(s.obstacleCalledFloorRate)) {
      if (!safest || s.obstacleCalledFloorRate < safest->summary.obstacleCalledFloorRate) safest = &r;
      if (!leastSafe || s.obstacleCalledFloorRate > leastSafe->summary.obstacleCalledFloorRate) leastSafe = &r;
    }
  }
  std::ostringstream o;
  if (bestIoU && worstIoU)
    o << "Best mean IoU (floor, obstacle): **" << bestIoU->config << "** (" << fmt("%.3f", meanIoU(bestIoU->counts))
      << "), worst: **" << worstIoU->config << "** (" << fmt("%.3f", meanIoU(worstIoU->counts)) << "). ";
  if (safest && leastSafe)
    o << "Fewest obstacle pixels called floor: **" << safest->config << "** ("
      << fmt("%.1f %%", 100 * safest->summary.obstacleCalledFloorRate) << "), most: **" << leastSafe->config << "** ("
      << fmt("%.1f %%", 100 * leastSafe->summary.obstacleCalledFloorRate) << ").";
  return o.str();
}

std::string paramDiff(const ParamValues& p, const ParamValues& def) {
  std::string s;
  for (const auto& [k, v] : p.values()) {
    if (def.values().count(k) && def.values().at(k) == v) continue;
    char b[96];
    std::snprintf(b, sizeof b, "%s%s=%g", s.empty() ? "" : ", ", k.c_str(), v);
    s += b;
  }
  return s.empty() ? "the defaults" : "`" + s + "`";
}

}  // namespace

std::vector<DetectorConfig> detectorConfigs(const ParamTable& table) {
  std::vector<DetectorConfig> out;
  const ParamValues def(&table);
  std::vector<std::string> detectors;
  for (const auto& s : table.specs()) {
    const std::string suffix = ".enabled";
    if (s.key.size() <= suffix.size() || s.key.compare(s.key.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string d = s.key.substr(0, s.key.size() - suffix.size());
    if (table.find("fusion.w_" + d)) detectors.push_back(d);
  }
  for (const auto& d : detectors) {
    DetectorConfig c;
    c.name = d;
    c.single = true;
    c.params = def;
    for (const auto& o : detectors) c.params.set(o + ".enabled", o == d ? 1 : 0);
    c.params.set("fusion.w_" + d, 1.0);
    if (table.find("fusion.mode")) c.params.set("fusion.mode", 0);
    c.description = d + " alone: " + paramDiff(c.params, def);
    out.push_back(std::move(c));
  }
  DetectorConfig fused;
  fused.name = "fused (default)";
  fused.params = def;
  std::string enabled;
  for (const auto& d : detectors)
    if (def.getBool(d + ".enabled")) enabled += (enabled.empty() ? "" : ", ") + d + " w=" + fmt("%g", def.get("fusion.w_" + d));
  fused.description = "the default parameters: weighted sum (Clarke eq. 8.1) of " + enabled + ", threshold " +
                      fmt("%g", def.get("fusion.threshold"));
  out.push_back(fused);
  if (table.find("fusion.mode")) {
    DetectorConfig med;
    med.name = "fused (column median)";
    med.params = def;
    med.params.set("fusion.mode", 1);
    med.description = "the default detectors, fused by the column-wise median of their contact rows (Lorigo et al.): " +
                      paramDiff(med.params, def);
    out.push_back(med);
  }
  return out;
}

ReportResult generateReport(const ReportOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  ReportResult res;
  auto progress = [&](const std::string& stage, int done, int total) {
    if (opt.progress) opt.progress(stage, done, total);
  };
  if (opt.outDir.empty()) {
    res.error = "no output folder given";
    return res;
  }
  if (opt.frames < 1) {
    res.error = "frames per scenario must be at least 1";
    return res;
  }
  const std::string figDir = opt.outDir + "/eval";
  std::error_code ec;
  fs::create_directories(figDir, ec);
  if (ec) {
    res.error = "cannot create folder '" + figDir + "': " + ec.message();
    return res;
  }
  auto writeFigure = [&](const std::string& name, const cv::Mat& img) {
    const std::string path = figDir + "/" + name;
    // Photographic comparison figures as JPEG keep the committed report small; plots stay PNG.
    const std::vector<int> flags = {cv::IMWRITE_JPEG_QUALITY, 88};
    if (!cv::imwrite(path, img, flags)) {
      res.warnings.push_back("cannot write figure '" + path + "'");
      return std::string();
    }
    res.figures.push_back(path);
    return "eval/" + name;
  };

  const ParamTable& table = builtinParamTable();
  const ParamValues defaults(&table);
  const std::vector<DetectorConfig> configs = detectorConfigs(table);
  EvalOptions eopt;
  eopt.maskMaxRange_m = 3.0;
  eopt.contactMaxRange_m = 2.0;

  std::vector<std::string> scenarios = opt.scenarios;
  if (scenarios.empty())
    for (const auto& n : sim::builtinScenarioNames())
      if (n != "ranging") scenarios.push_back(n);

  std::ostringstream md;
  std::ostringstream simSection, realSection, rangingSection;
  std::map<std::string, std::string> simFigures, scenarioDescription;

  // ---- simulator scenarios --------------------------------------------------
  int step = 0;
  const int simSteps = static_cast<int>(scenarios.size() * (1 + configs.size()));
  for (const auto& name : scenarios) {
    std::string err;
    const auto sc = sim::loadScenario(name, err);
    if (!sc) {
      res.error = "scenario '" + name + "': " + err;
      return res;
    }
    scenarioDescription[name] = sc->description;
    const std::vector<SimFrame> frames = renderScenario(*sc, opt.frames);
    progress("simulator: " + name, ++step, simSteps);
    const int figFrame = opt.frames / 2;
    std::vector<std::pair<std::string, cv::Mat>> tiles{{"input (" + name + ")", frames[figFrame].frame.image}};
    cv::Mat1b unscored;
    for (const auto& c : configs) {
      Pipeline pipeline(sc->camera);
      if (unscored.empty()) unscored = unscoredMask(pipeline.ground(), eopt.maskMaxRange_m);
      ScoreRow row;
      row.dataset = name;
      row.config = c.name;
      row.single = c.single;
      std::vector<double> ms;
      for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
        std::string perr;
        const FrameResultPtr r = pipeline.process(frames[i].frame, c.params, &perr);
        if (!r) {
          res.error = "pipeline failed on '" + name + "': " + perr;
          return res;
        }
        ms.push_back(r->timing("total"));
        row.counts.add(evaluateFrame(r->seg.obstacleMask, frames[i].label,
                                     rangesPerColumn(r->seg.contacts, sc->camera.width), pipeline.ground(), eopt));
        if (i == figFrame) tiles.emplace_back(c.name, maskOverlay(frames[i].frame.image, r->seg.obstacleMask, unscored));
      }
      row.summary = summarize(row.counts);
      row.medianTotal_ms = median(ms);
      res.sim.push_back(row);
      progress("simulator: " + name, ++step, simSteps);
    }
    tiles.emplace_back("ground truth", maskOverlay(frames[figFrame].frame.image, frames[figFrame].label, unscored));
    simFigures[name] = writeFigure("compare_" + name + ".jpg", tileFigure(tiles, 4));
  }
  res.simTotal = totals(res.sim, configs, "all scenarios");

  // ---- real RGB-D frames ------------------------------------------------------
  struct RealFrame {
    std::string name, colour, depth;
    DepthEncoding enc;
    std::string origin;
  };
  const std::vector<RealFrame> realFrames{
      {"TUM", "TUM_color.png", "TUM_depth.png", DepthEncoding::TumPng, "TUM RGB-D, office, grey floor"},
      {"SUN", "SUN_color.jpg", "SUN_depth.png", DepthEncoding::SunRotated, "SUN RGB-D, corridor, patterned carpet"},
      {"NYU", "NYU_color.ppm", "NYU_depth.pgm", DepthEncoding::NyuDisparity, "NYU Depth v2 raw, basement, concrete"}};
  std::ostringstream planeTable;
  std::map<std::string, std::string> realFigures;
  bool haveReal = false;
  if (!opt.realDataDir.empty()) {
    const std::string dir = opt.realDataDir + "/rgbd-frames";
    if (!fs::is_directory(dir, ec)) {
      res.warnings.push_back("no real frames: '" + dir + "' is not a folder");
    } else {
      int rstep = 0;
      for (const auto& rf : realFrames) {
        progress("real frames", ++rstep, static_cast<int>(realFrames.size()));
        const cv::Mat colour = cv::imread(dir + "/" + rf.colour, cv::IMREAD_COLOR);
        std::string err;
        cv::Mat raw = rf.enc == DepthEncoding::NyuDisparity ? readPgm16(dir + "/" + rf.depth, err)
                                                            : cv::imread(dir + "/" + rf.depth, cv::IMREAD_UNCHANGED);
        if (colour.empty() || raw.empty() || raw.type() != CV_16UC1) {
          res.warnings.push_back("real frame " + rf.name + ": cannot read " +
                                 (colour.empty() ? rf.colour : rf.depth + (err.empty() ? " as 16-bit" : ": " + err)));
          continue;
        }
        if (colour.size() != raw.size()) {
          res.warnings.push_back("real frame " + rf.name + ": colour and depth differ in size");
          continue;
        }
        const cv::Mat1f depth = decodeDepth(raw, rf.enc);
        const DepthLabels labels = deriveFloorLabels(depth, DepthLabelOptions{});
        if (!labels.ok) {
          res.warnings.push_back("real frame " + rf.name + ": " + labels.error);
          continue;
        }
        haveReal = true;
        const Mount& m = labels.camera.mount;
        planeTable << "| " << rf.name << " | " << rf.origin << " | " << fmt("%.3f m", m.height_m) << " | "
                   << fmt("%.1f°", m.pitch_deg) << " | " << fmt("%.1f°", m.roll_deg) << " | " << labels.inliers
                   << " | " << fmt("%.1f mm", labels.rms_m * 1000) << " | "
                   << fmt("%.0f %%", 100.0 * cv::countNonZero(labels.valid) / labels.valid.total()) << " |\n";
        Frame f;
        f.image = colour;
        f.name = rf.name;
        cv::Mat1b unscored, invalid;
        cv::bitwise_not(labels.valid, invalid);
        cv::Mat depthVis;
        depth.convertTo(depthVis, CV_8U, 255.0 / 6.0);
        cv::applyColorMap(depthVis, depthVis, cv::COLORMAP_VIRIDIS);
        depthVis.setTo(cv::Scalar(0, 0, 0), invalid);
        std::vector<std::pair<std::string, cv::Mat>> tiles{{"input (" + rf.name + ")", colour},
                                                           {"depth (0-6 m)", depthVis}};
        for (const auto& c : configs) {
          Pipeline pipeline(labels.camera);
          if (unscored.empty()) unscored = unscoredMask(pipeline.ground(), eopt.maskMaxRange_m, labels.valid);
          std::string perr;
          const FrameResultPtr r = pipeline.process(f, c.params, &perr);
          if (!r) {
            res.warnings.push_back("real frame " + rf.name + ": " + perr);
            break;
          }
          ScoreRow row;
          row.dataset = rf.name;
          row.config = c.name;
          row.single = c.single;
          row.counts = evaluateFrame(r->seg.obstacleMask, labels.label, rangesPerColumn(r->seg.contacts, colour.cols),
                                     pipeline.ground(), eopt, labels.valid);
          row.summary = summarize(row.counts);
          row.medianTotal_ms = r->timing("total");
          res.real.push_back(row);
          tiles.emplace_back(c.name, maskOverlay(colour, r->seg.obstacleMask, unscored));
        }
        tiles.emplace_back("depth-derived labels", maskOverlay(colour, labels.label, unscored));
        realFigures[rf.name] = writeFigure("real_" + rf.name + ".jpg", tileFigure(tiles, 4));
      }
      res.realTotal = totals(res.real, configs, "real frames");
    }
  }

  // ---- Clarke's ranging experiment ----------------------------------------------
  std::string rangingFigure;
  if (opt.ranging) {
    std::vector<RangingMethod> methods;
    for (const auto& c : configs)
      if (c.name == "colour" || c.name == "edge" || c.name == "fused (default)") methods.push_back({c.name, c.params});
    methods.push_back({"ground-truth mask", defaults, true});
    const auto dists = opt.rangingDistances_m.empty() ? clarkeRangingDistances() : opt.rangingDistances_m;
    res.ranging = runRangingExperiment(methods, dists, opt.rangingFrames,
                                       [&](int d, int n) { progress("ranging experiment", d, n); });
    rangingFigure = writeFigure("ranging.png", drawRangingPlot(res.ranging));
  }

  // ---- the Markdown ------------------------------------------------------------
  md << "# Sightline — evaluation of the obstacle detectors\n\n"
     << "Generated by `sightline-cli report`; do not edit by hand — regenerate it. From the repository root "
        "(`sightline-cli` is `<build dir>/app/sightline-cli`; the real frames are read from `../shared/data/real` "
        "unless `--real-data DIR` says otherwise):\n\n"
     << "```\n" << (opt.command.empty() ? "sightline-cli report --out docs" : opt.command) << "\n```\n\n"
     << "Everything below (tables, figures, the ranking sentences) is computed by that command; the "
        "*why* paragraphs beside the hard cases explain failure mechanisms and were written against these "
        "results. The simulator is deterministic (fixed seeds), so the numbers reproduce exactly on the same "
        "build; the milliseconds do not (they are wall time on a shared machine — speed is measured by the "
        "Google Benchmarks, not here).\n\n";

  md << "## How it is measured\n\n"
     << "- **Simulator:** each built-in scenario is rendered for " << opt.frames
     << " frames at 10 frames/s while the robot wanders (the scripted drive of `sightline-cli render`), with "
        "per-pixel ground truth from the renderer. Every detector configuration runs on the same frames, in order "
        "(the colour model adapts and the time derivative sees the previous frame, as on a robot).\n"
     << "- **Floor IoU ≤ 3 m:** intersection over union of the floor, counted over pixels below the horizon whose "
        "floor point lies within 3 m of the robot.\n"
     << "- **Obstacle called floor:** of the obstacle pixels in that region, the fraction the detector calls floor — "
        "the dangerous error. *Floor called obstacle* is the converse (false alarms; they cost mobility, not "
        "safety).\n"
     << "- **Contacts / range error:** for every image column whose true floor contact (lowest obstacle pixel) is "
        "within 2 m, the detector's contact in the same column; *recall* = fraction of such columns with a "
        "predicted contact, error = |predicted − true range| (absolute, and relative to the true range), median "
        "and 90th percentile.\n"
     << "- **Pooled tables** add the pixel and contact counts of all datasets (large scenes weigh more).\n\n"
     << "Detector configurations:\n\n";
  for (const auto& c : configs) md << "- **" << c.name << "** — " << c.description << "\n";
  md << "\n";

  md << "## Headline\n\n"
     << "| data | detector | floor IoU ≤3 m | obstacle IoU | obstacle called floor | median range error | median rel. error | p90 "
        "range error |\n|---|---|---:|---:|---:|---:|---:|---:|\n";
  md << headlineRow("simulator, all " + std::to_string(scenarios.size()) + " scenarios", byName(res.simTotal, "fused (default)"), "");
  md << headlineRow("simulator, all " + std::to_string(scenarios.size()) + " scenarios", bestSingle(res.simTotal),
                    "best single: ");
  if (haveReal) {
    md << headlineRow("real RGB-D, 3 frames (depth-derived labels)", byName(res.realTotal, "fused (default)"), "");
    md << headlineRow("real RGB-D, 3 frames (depth-derived labels)", bestSingle(res.realTotal), "best single: ");
  }
  if (opt.ranging) {
    md << "\nRanging (Clarke sec. 9.1, simulated): mean distance error over all positions — ";
    for (size_t m = 0; m < res.ranging.methods.size(); ++m)
      md << (m ? ", " : "") << res.ranging.methods[m] << " " << fmt("%.1f %%", 100 * res.ranging.overallMeanRelError(m));
    md << " (thesis: colour 23 %, edge 16 %).\n";
  }
  {
    // Pooling weighs by pixels: say how much of the obstacle count one scene holds.
    long long all = 0, most = 0;
    std::string mostName;
    for (const auto& r : res.sim)
      if (r.config == "fused (default)") {
        all += r.counts.gtObstacle;
        if (r.counts.gtObstacle > most) {
          most = r.counts.gtObstacle;
          mostName = r.dataset;
        }
      }
    if (all > 0)
      md << "\nOf all scored obstacle pixels in the simulator, " << fmt("%.0f %%", 100.0 * most / all) << " are in *"
         << mostName << "*, so the pooled obstacle IoU and obstacle-called-floor rate are largely that scene's; "
         << "read the per-scenario tables for the others.\n";
  }
  md << "\n\"Best single\" is the single detector with the highest pooled mean of floor IoU and obstacle IoU. "
        "(Floor IoU alone would crown a detector that calls almost everything floor: the time derivative has a high "
        "floor IoU because it reports only what moves, and misses most obstacles.)\n\n";

  md << "### All configurations, pooled over the simulator scenarios\n\n" << formatScoreTable(res.simTotal, false)
     << "\n";

  // Where each configuration fails: its worst scenarios by each kind of error.
  md << "## Where each detector fails\n\n";
  for (const auto& c : configs) {
    const ScoreRow *miss = nullptr, *alarm = nullptr;
    for (const auto& r : res.sim) {
      if (r.config != c.name) continue;
      const auto& su = r.summary;
      if (std::isfinite(su.obstacleCalledFloorRate) &&
          (!miss || su.obstacleCalledFloorRate > miss->summary.obstacleCalledFloorRate))
        miss = &r;
      if (std::isfinite(su.floorCalledObstacleRate) &&
          (!alarm || su.floorCalledObstacleRate > alarm->summary.floorCalledObstacleRate))
        alarm = &r;
    }
    const ScoreRow* tot = byName(res.simTotal, c.name);
    md << "- **" << c.name << "**";
    if (tot) md << " (pooled mean IoU " << fmt("%.3f", meanIoU(tot->counts)) << ")";
    md << ". ";
    const std::string note = detectorNote(c.name);
    if (!note.empty()) md << note << " ";
    if (miss)
      md << "Most obstacle pixels called floor: *" << miss->dataset << "* ("
         << fmt("%.1f %%", 100 * miss->summary.obstacleCalledFloorRate) << ")";
    if (alarm)
      md << "; most floor called obstacle: *" << alarm->dataset << "* ("
         << fmt("%.1f %%", 100 * alarm->summary.floorCalledObstacleRate) << ")";
    md << ".\n";
  }
  md << "\nRange errors: a median range error of a metre or more (corridor, carpet, dim for some detectors) is "
        "never a ranging error — the ground model is exact in the simulator (see the ground-truth row of the ranging "
        "experiment) — but a false contact: a floor feature (grout line, carpet lattice, shadow edge) called "
        "obstacle in front of the true obstacle, so the contact is much nearer than the truth.\n\n";

  md << "## Simulator scenarios\n\n";
  for (const auto& name : scenarios) {
    std::vector<ScoreRow> rows;
    for (const auto& r : res.sim)
      if (r.dataset == name) rows.push_back(r);
    md << "### " << name << (isHardCase(name) ? " (hard case)" : "") << "\n\n"
       << scenarioDescription[name] << "\n\n"
       << formatScoreTable(rows, false) << "\n"
       << rankingSentence(rows) << "\n\n";
    const std::string note = hardCaseNote(name);
    if (!note.empty()) md << "*Why:* " << note << "\n\n";
    if (!simFigures[name].empty())
      md << "![" << name << ": input, each detector's obstacle mask (red), the fusions, ground truth; grey = not "
         << "scored (above the horizon or beyond 3 m)](" << simFigures[name] << ")\n\n";
  }

  md << "## Real RGB-D frames (labels derived from depth)\n\n";
  if (!haveReal) {
    md << "Not evaluated in this run (no real-data folder was given or it could not be read: pass "
          "`--real-data DIR`).\n\n";
  } else {
    md << "**The floor labels here are derived from depth, not drawn by hand.** For each frame the depth image is "
          "decoded (TUM: value/5000 m; SUN: 16-bit rotate right by 3 → mm; NYU raw: big-endian PGM, "
          "351.3/(1092.5 − raw) m), back-projected with fx = fy = 525, cx = 319.5, cy = 239.5, and a plane is fitted "
          "by RANSAC (2 cm inlier band, normal within 50° of the camera's down axis) to the points of the lower 45 % "
          "of the image, then refined by least squares. A pixel whose 3-D point lies within 2.5 cm of the plane is "
          "floor; every other pixel with depth is obstacle; pixels without depth are not scored (grey). The camera "
          "height, pitch and roll read off the plane give the frame's camera mount, so the pipeline's ground model "
          "(horizon, ranges) applies. Errors of this labelling: depth noise grows with range (a Kinect's is ~1–4 cm "
          "at 2–3 m), so distant floor may fall outside the band and be labelled obstacle, and flat things lower than "
          "2.5 cm (a mat, a cable, a shadow of course) are labelled floor. One frame per dataset: the time "
          "derivative sees no previous frame and reports nothing, and the colour model is learned from this one "
          "frame's safe region.\n\n"
       << "| frame | origin | camera height | pitch | roll | plane inliers | inlier RMS | pixels with depth |\n"
       << "|---|---|---:|---:|---:|---:|---:|---:|\n"
       << planeTable.str() << "\n"
       << "Source: `" << "PROVENANCE.md" << "` of the real-data folder (Open3D test data, MIT; TUM CC BY 4.0; SUN "
          "RGB-D; NYU Depth v2).\n\n"
       << "### Pooled over the three frames\n\n" << formatScoreTable(res.realTotal, false) << "\n";
    for (const auto& rf : realFrames) {
      std::vector<ScoreRow> rows;
      for (const auto& r : res.real)
        if (r.dataset == rf.name) rows.push_back(r);
      if (rows.empty()) continue;
      md << "### " << rf.name << " — " << rf.origin << "\n\n" << formatScoreTable(rows, false) << "\n"
         << rankingSentence(rows) << "\n\n";
      if (!realFigures[rf.name].empty())
        md << "![" << rf.name << ": input, depth, each detector's mask, the fusions, the depth-derived labels]("
           << realFigures[rf.name] << ")\n\n";
    }
  }

  if (opt.ranging) {
    const RangingResult& rr = res.ranging;
    const sim::Scenario rs = sim::rangingScenario(0.3);
    const Mount& m = rs.camera.mount;
    md << "## Clarke's ranging experiment (seed 003 sec. 9.1), in the simulator\n\n"
       << "Five orange balls (radius " << fmt("%.0f mm", rs.world.balls.empty() ? 0 : rs.world.balls[0].radius_m * 1000)
       << ") at −60°, −30°, 0°, 30°, 60° from the camera, moved from 500 mm to 100 mm in 50 mm steps, on carpet. "
       << "As on the i-Rat, the camera is low and pitched down so that 100 mm is in view and ±60° is inside the "
          "field of view: height "
       << fmt("%.2f m", m.height_m) << ", pitch " << fmt("%.0f°", m.pitch_deg) << ", horizontal field of view "
       << fmt("%.0f°", 2 * std::atan(rs.camera.width / (2 * rs.camera.fx)) * 180 / M_PI) << ", " << fmt("%.2f m", m.x_m)
       << " ahead of the robot centre (the Sightline default camera, 0.20 m high with a 70° field of view, cannot "
          "see 100 mm nor ±60°). The actual distance is camera to ball centre (as Clarke measured); the perceived "
          "distance is the nearest floor contact within the ball's image columns, measured from the camera, averaged "
          "over "
       << rr.framesPerPosition
       << " frames with independent sensor noise (Clarke averaged three photos). The error is |perceived − "
          "actual| / actual, averaged over the balls that were detected. The **ground-truth mask** row runs the same "
          "contact extraction on the renderer's label: its error is the part that no detector can remove: the "
          "bottom of a ball's silhouette projects onto the floor a little in front of its centre, so measuring to "
          "the centre (as Clarke did) biases every method short — by a few millimetres at 100–150 mm, nothing "
          "beyond 300 mm.\n\n";
    if (!rangingFigure.empty())
      md << "![Perceived vs actual distance and mean error per distance](" << rangingFigure << ")\n\n";
    md << "| actual (mm) |";
    for (const auto& name : rr.methods) md << " " << name << " err |";
    md << "\n|---:|";
    for (size_t i = 0; i < rr.methods.size(); ++i) md << "---:|";
    md << "\n";
    for (size_t d = 0; d < rr.distances_m.size(); ++d) {
      md << "| " << fmt("%.0f", rr.distances_m[d] * 1000) << " |";
      for (size_t mi = 0; mi < rr.methods.size(); ++mi) {
        md << " " << fmt("%.1f %%", 100 * rr.meanRelError[mi][d]);
        if (rr.missed[mi][d]) md << " (" << rr.missed[mi][d] << " missed)";
        md << " |";
      }
      md << "\n";
    }
    md << "| **mean** |";
    for (size_t mi = 0; mi < rr.methods.size(); ++mi) md << " **" << fmt("%.1f %%", 100 * rr.overallMeanRelError(mi)) << "** |";
    md << "\n\nThesis (real i-Rat, lookup-table ranging): colour 23 %, edge 16 % average error. The simulator "
          "removes two of Clarke's error sources — the sparse, low-pass-filtered lookup table (here the ground "
          "model is exact) and a camera whose height and tilt drift — so errors here are smaller than his "
          "wherever the detector finds the ball's base; what remains is the detector's. In these runs the edge "
          "detector reads long (perceived > actual): after eight blur passes the ball's lower outline blends into "
          "the carpet and its soft contact shadow, so the lowest surviving edge lies up on the ball — the failure "
          "Clarke describes at 100 mm (the top edge of the ball taken as the nearest obstacle), here at every "
          "distance, worst at 150–250 mm where the ball is largest in the image.\n\n"
       << "Perceived distance per ball (mm; – = not detected):\n\n";
    for (size_t mi = 0; mi < rr.methods.size(); ++mi) {
      md << "<details><summary>" << rr.methods[mi] << "</summary>\n\n| actual (mm) |";
      for (double b : rr.bearings_deg) md << " " << fmt("%+.0f°", b) << " |";
      md << "\n|---:|";
      for (size_t b = 0; b < rr.bearings_deg.size(); ++b) md << "---:|";
      md << "\n";
      for (size_t d = 0; d < rr.distances_m.size(); ++d) {
        md << "| " << fmt("%.0f", rr.distances_m[d] * 1000) << " |";
        for (double v : rr.perceived_m[mi][d]) md << " " << fmt("%.0f", v * 1000) << " |";
        md << "\n";
      }
      md << "\n</details>\n\n";
    }
  }
  if (!res.warnings.empty()) {
    md << "## Warnings of this run\n\n";
    for (const auto& w : res.warnings) md << "- " << w << "\n";
    md << "\n";
  }
  res.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  md << "---\nGenerated in " << fmt("%.0f s", res.elapsed_s) << ".\n";

  res.markdownPath = opt.outDir + "/evaluation.md";
  const std::string werr = writeFileAtomic(res.markdownPath, md.str());
  if (!werr.empty()) res.error = werr;
  return res;
}

}  // namespace sightline
