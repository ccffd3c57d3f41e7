// `sightline-cli report`, the data steps: render the data sets, run every
// detector configuration on them, score, write the figures; then the Markdown
// (report_markdown.cpp, prose from resources/report/evaluation.md.tpl).
#include "sightline/eval/report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "report_steps.hpp"
#include "sightline/common/stats.hpp"
#include "sightline/eval/depth_labels.hpp"
#include "sightline/eval/scripted_drive.hpp"
#include "sightline/geometry/floor_mask.hpp"
#include "sightline/perception/segmenter.hpp"
#include "sightline/pipeline/pipeline.hpp"
#include "sightline/sim/simulation.hpp"

namespace fs = std::filesystem;

namespace sightline {
namespace {

using report_detail::fmt;
using report_detail::RealFrameEntry;
using report_detail::ReportData;

// The state of one report run, shared by its steps.
struct Run {
  const ReportOptions& opt;
  ReportResult& res;
  ReportData& data;
  std::string figDir;
  EvalOptions eopt;
  int simStep = 0;

  void progress(const std::string& stage, int done, int total) const {
    if (opt.progress) opt.progress(stage, done, total);
  }
  // Writes outDir/eval/<name>; the path relative to outDir, or "" and a warning.
  std::string writeFigure(const std::string& name, const cv::Mat& img) {
    const std::string path = figDir + "/" + name;
    // Photographic comparison figures as JPEG keep the committed report small; plots stay PNG.
    const std::vector<int> flags = {cv::IMWRITE_JPEG_QUALITY, 88};
    if (!cv::imwrite(path, img, flags)) {
      res.warnings.push_back("cannot write figure '" + path + "'");
      return std::string();
    }
    res.figures.push_back(path);
    return "eval/" + name;
  }
};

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

// Pixels outside the scored region (above the horizon, beyond the range, or
// where `valid` is given and zero): greyed out in the figures.
cv::Mat1b unscoredMask(const GroundModel& g, double maxRange_m, const cv::Mat& valid = cv::Mat()) {
  cv::Mat1b scored = floorVisibleMask(g, maxRange_m);
  if (!valid.empty()) scored.setTo(0, valid == 0);
  cv::Mat1b unscored;
  cv::bitwise_not(scored, unscored);
  return unscored;
}

// Per configuration, the rows of every dataset summed (times: median of the medians).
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

// ---- step: a simulator scenario ---------------------------------------------

// One configuration over a scenario's frames, in order (the colour model adapts,
// the time derivative sees the previous frame): its score row and the tile of
// frame `figFrame`. False with res.error set if the pipeline fails.
bool runConfiguration(Run& run, const std::string& name, const CameraModel& camera,
                      const std::vector<SimFrame>& frames, const DetectorConfig& c, int figFrame,
                      cv::Mat1b& unscored, ScoreRow& row, cv::Mat& tile) {
  Pipeline pipeline(camera);
  if (unscored.empty()) unscored = unscoredMask(pipeline.ground(), run.eopt.maskMaxRange_m);
  row.dataset = name;
  row.config = c.name;
  row.single = c.single;
  std::vector<double> ms;
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    std::string perr;
    const FrameResultPtr r = pipeline.process(frames[i].frame, c.params, &perr);
    if (!r) {
      run.res.error = "pipeline failed on '" + name + "': " + perr;
      return false;
    }
    ms.push_back(r->timing("total"));
    row.counts.add(evaluateFrame(r->seg.obstacleMask, frames[i].label,
                                 rangesPerColumn(r->seg.contacts, camera.width), pipeline.ground(), run.eopt));
    if (i == figFrame) tile = maskOverlay(frames[i].frame.image, r->seg.obstacleMask, unscored);
  }
  row.summary = summarize(row.counts);
  row.medianTotal_ms = median(ms);
  return true;
}

// Renders one scenario, runs and scores every configuration on it and writes
// its comparison figure. False with res.error set on failure.
bool evaluateScenario(Run& run, const std::string& name) {
  const int simSteps = static_cast<int>(run.data.scenarios.size() * (1 + run.data.configs.size()));
  std::string err;
  const auto sc = sim::loadScenario(name, err);
  if (!sc) {
    run.res.error = "scenario '" + name + "': " + err;
    return false;
  }
  run.data.scenarioDescription[name] = sc->description;
  const std::vector<SimFrame> frames = renderScenario(*sc, run.opt.frames);
  run.progress("simulator: " + name, ++run.simStep, simSteps);
  const int figFrame = run.opt.frames / 2;
  std::vector<std::pair<std::string, cv::Mat>> tiles{{"input (" + name + ")", frames[figFrame].frame.image}};
  cv::Mat1b unscored;
  for (const auto& c : run.data.configs) {
    ScoreRow row;
    cv::Mat tile;
    if (!runConfiguration(run, name, sc->camera, frames, c, figFrame, unscored, row, tile)) return false;
    run.res.sim.push_back(row);
    tiles.emplace_back(c.name, tile);
    run.progress("simulator: " + name, ++run.simStep, simSteps);
  }
  tiles.emplace_back("ground truth", maskOverlay(frames[figFrame].frame.image, frames[figFrame].label, unscored));
  run.data.simFigures[name] = run.writeFigure("compare_" + name + ".jpg", tileFigure(tiles, 4));
  return true;
}

// ---- step: the real RGB-D frames --------------------------------------------

}  // namespace

cv::Mat1b report_detail::contactLabel(const cv::Mat1b& label, const cv::Mat1b& valid) {
  cv::Mat1b out = label.clone();
  if (valid.size() != label.size()) return out;
  for (int u = 0; u < label.cols; ++u)
    for (int v = label.rows - 1; v >= 0 && !valid(v, u); --v) out(v, u) = 0;
  return out;
}

namespace {

struct RealFrameSpec {
  std::string name, colour, depth;
  DepthEncoding enc;
  std::string origin;
  bool nyuRaw = false;  // raw Kinect depth, not registered to the colour camera (NYU Depth v2 raw)
};

const std::vector<RealFrameSpec>& realFrameSpecs() {
  static const std::vector<RealFrameSpec> specs{
      {"TUM", "TUM_color.png", "TUM_depth.png", DepthEncoding::TumPng, "TUM RGB-D, office, grey floor"},
      {"SUN", "SUN_color.jpg", "SUN_depth.png", DepthEncoding::SunRotated, "SUN RGB-D, corridor, patterned carpet"},
      {"NYU", "NYU_color.ppm", "NYU_depth.pgm", DepthEncoding::NyuDisparity, "NYU Depth v2 raw, basement, concrete", true}};
  return specs;
}

// Colour image and decoded depth of one frame; "" or what was wrong.
std::string readRealFrame(const std::string& dir, const RealFrameSpec& rf, cv::Mat& colour, cv::Mat1f& depth) {
  colour = cv::imread(dir + "/" + rf.colour, cv::IMREAD_COLOR);
  std::string err;
  const cv::Mat raw = readDepth16(dir + "/" + rf.depth, err);
  if (colour.empty() || raw.empty())
    return "cannot read " + (colour.empty() ? rf.colour : rf.depth + (err.empty() ? " as 16-bit" : ": " + err));
  if (colour.size() != raw.size()) return "colour and depth differ in size";
  depth = decodeDepth(raw, rf.enc);
  if (rf.nyuRaw) {  // seen from the colour camera (NYU toolbox calibration), as TUM's and SUN's are
    cv::Matx33d R;
    cv::Vec3d t;
    report_detail::nyuDepthToColour(R, t);
    depth = report_detail::registerDepthToColour(depth, report_detail::nyuDepthK(), report_detail::nyuColourK(), R, t,
                                                 colour.size());
  }
  return {};
}

// The labels' and the pipeline's intrinsics: the colour camera's (NYU's own
// calibration for its registered raw depth; PrimeSense defaults otherwise).
DepthLabelOptions labelOptions(const RealFrameSpec& rf) {
  DepthLabelOptions o;
  if (rf.nyuRaw) {
    const report_detail::PinholeK k = report_detail::nyuColourK();
    o.fx = k.fx, o.fy = k.fy, o.cx = k.cx, o.cy = k.cy;
  }
  return o;
}

std::string planeRow(const RealFrameSpec& rf, const DepthLabels& labels) {
  const Mount& m = labels.camera.mount;
  return "| " + rf.name + " | " + rf.origin + " | " + fmt("%.3f m", m.height_m) + " | " + fmt("%.1f°", m.pitch_deg) +
         " | " + fmt("%.1f°", m.roll_deg) + " | " + std::to_string(labels.inliers) + " | " +
         fmt("%.1f mm", labels.rms_m * 1000) + " | " +
         fmt("%.0f %%", 100.0 * cv::countNonZero(labels.valid) / labels.valid.total()) + " |\n";
}

// Depth 0..6 m in a colour map, black where it is missing.
cv::Mat depthTile(const cv::Mat1f& depth, const cv::Mat1b& valid) {
  cv::Mat1b invalid;
  cv::bitwise_not(valid, invalid);
  cv::Mat vis;
  depth.convertTo(vis, CV_8U, 255.0 / 6.0);
  cv::applyColorMap(vis, vis, cv::COLORMAP_VIRIDIS);
  vis.setTo(cv::Scalar(0, 0, 0), invalid);
  return vis;
}

// Labels one real frame from its depth, runs and scores every configuration on
// it and writes its figure; problems become warnings (the report goes on).
void evaluateRealFrame(Run& run, const std::string& dir, const RealFrameSpec& rf) {
  cv::Mat colour;
  cv::Mat1f depth;
  const std::string rerr = readRealFrame(dir, rf, colour, depth);
  if (!rerr.empty()) {
    run.res.warnings.push_back("real frame " + rf.name + ": " + rerr);
    return;
  }
  const DepthLabels labels = deriveFloorLabels(depth, labelOptions(rf));
  if (!labels.ok) {
    run.res.warnings.push_back("real frame " + rf.name + ": " + labels.error);
    return;
  }
  RealFrameEntry entry{rf.name, rf.origin, planeRow(rf, labels), ""};
  const cv::Mat1b contactGt = report_detail::contactLabel(labels.label, labels.valid);
  Frame f;
  f.image = colour;
  f.name = rf.name;
  cv::Mat1b unscored, fusedMask;
  std::vector<std::pair<std::string, cv::Mat>> tiles{{"input (" + rf.name + ")", colour},
                                                     {"depth (0-6 m)", depthTile(depth, labels.valid)}};
  for (const auto& c : run.data.configs) {
    Pipeline pipeline(labels.camera);
    if (unscored.empty()) unscored = unscoredMask(pipeline.ground(), run.eopt.maskMaxRange_m, labels.valid);
    std::string perr;
    const FrameResultPtr r = pipeline.process(f, c.params, &perr);
    if (!r) {
      run.res.warnings.push_back("real frame " + rf.name + ": " + perr);
      break;
    }
    ScoreRow row;
    row.dataset = rf.name;
    row.config = c.name;
    row.single = c.single;
    row.counts = evaluateFrame(r->seg.obstacleMask, contactGt, rangesPerColumn(r->seg.contacts, colour.cols),
                               pipeline.ground(), run.eopt, labels.valid);
    row.summary = summarize(row.counts);
    row.medianTotal_ms = r->timing("total");
    run.res.real.push_back(row);
    tiles.emplace_back(c.name, maskOverlay(colour, r->seg.obstacleMask, unscored));
    if (c.name == kFusedDefaultConfig) fusedMask = r->seg.obstacleMask.clone();
  }
  tiles.emplace_back("depth-derived labels", maskOverlay(colour, labels.label, unscored));
  // Where the default fusion loses its floor IoU (yellow: obstacle called floor, blue: floor called obstacle).
  if (!fusedMask.empty())
    tiles.emplace_back(std::string(kFusedDefaultConfig) + ": errors",
                       report_detail::errorOverlay(colour, fusedMask, labels.label, unscored));
  entry.figure = run.writeFigure("real_" + rf.name + ".jpg", tileFigure(tiles, 4));
  run.data.real.push_back(std::move(entry));
}

void evaluateRealFrames(Run& run) {
  const std::string dir = run.opt.realDataDir + "/rgbd-frames";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    run.res.warnings.push_back("no real frames: '" + dir + "' is not a folder");
    return;
  }
  int step = 0;
  for (const auto& rf : realFrameSpecs()) {
    run.progress("real frames", ++step, static_cast<int>(realFrameSpecs().size()));
    evaluateRealFrame(run, dir, rf);
  }
  run.res.realTotal = totals(run.res.real, run.data.configs, "real frames");
}

// ---- step: the hand-labelled corridor frame and the real sequence ----------------

void evaluateRealExtra(Run& run) {
  using Fn = report_detail::RealExtraResult (*)(const std::string&, const std::vector<DetectorConfig>&,
                                                const EvalOptions&);
  const std::pair<const char*, Fn> sets[] = {{"gmrpd-corridor", report_detail::evaluateGmrpd},
                                             {"nyu-raw-sequence", report_detail::evaluateNyuSequence}};
  int step = 0;
  for (const auto& [folder, fn] : sets) {
    run.progress("real data", ++step, 2);
    const std::string dir = run.opt.realDataDir + "/" + folder;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      run.res.warnings.push_back(std::string("no ") + folder + ": '" + dir + "' is not a folder");
      continue;
    }
    report_detail::RealExtraResult r = fn(dir, run.data.configs, run.eopt);
    if (!r.error.empty()) {
      run.res.warnings.push_back(std::string(folder) + ": " + r.error);
      continue;
    }
    run.res.realExtra.insert(run.res.realExtra.end(), r.rows.begin(), r.rows.end());
    run.data.realExtra.push_back({r.name, r.note, run.writeFigure("real_" + r.name + ".jpg", tileFigure(r.tiles, 4))});
  }
}

// ---- step: Clarke's ranging experiment ----------------------------------------

void runRanging(Run& run) {
  const auto methods = rangingMethods(run.data.configs, ParamValues(&builtinParamTable()));
  const auto dists = run.opt.rangingDistances_m.empty() ? clarkeRangingDistances() : run.opt.rangingDistances_m;
  run.res.ranging = runRangingExperiment(methods, dists, run.opt.rangingFrames,
                                         [&](int d, int n) { run.progress("ranging experiment", d, n); });
  run.data.rangingFigure = run.writeFigure("ranging.png", drawRangingPlot(run.res.ranging));
}

// Checks the options and creates outDir/eval; "" or what was wrong.
std::string prepare(const ReportOptions& opt, const std::string& figDir) {
  if (opt.outDir.empty()) return "no output folder given";
  if (opt.frames < 1) return "frames per scenario must be at least 1";
  std::error_code ec;
  fs::create_directories(figDir, ec);
  if (ec) return "cannot create folder '" + figDir + "': " + ec.message();
  return {};
}

}  // namespace

ReportResult generateReport(const ReportOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  ReportResult res;
  ReportData data;
  Run run{opt, res, data, opt.outDir + "/eval", EvalOptions{}};
  res.error = prepare(opt, run.figDir);
  if (!res.error.empty()) return res;
  run.eopt.maskMaxRange_m = 3.0;
  run.eopt.contactMaxRange_m = 2.0;
  data.configs = reportConfigurations(builtinParamTable());
  if (!opt.configs.empty()) {
    std::vector<DetectorConfig> keep;
    for (const auto& c : data.configs)
      if (std::find(opt.configs.begin(), opt.configs.end(), c.name) != opt.configs.end()) keep.push_back(c);
    if (keep.empty()) {
      res.error = "none of the requested configurations exists";
      return res;
    }
    data.configs = std::move(keep);
  }
  for (auto& c : data.configs)
    for (const auto& a : opt.sets) {
      const std::string err = c.params.applyAssignment(a);
      if (!err.empty()) {
        res.error = "--set " + a + ": " + err;
        return res;
      }
    }
  data.scenarios = opt.scenarios;
  if (data.scenarios.empty())
    for (const auto& n : sim::perceptionScenarioNames())
      if (n != "ranging") data.scenarios.push_back(n);

  for (const auto& name : data.scenarios)
    if (!evaluateScenario(run, name)) return res;
  res.simTotal = totals(res.sim, data.configs, "all scenarios");
  if (!opt.realDataDir.empty()) {
    evaluateRealFrames(run);
    evaluateRealExtra(run);
  }
  if (opt.ranging) runRanging(run);

  res.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.markdownPath = opt.outDir + "/evaluation.md";
  std::string md;
  try {
    md = report_detail::reportMarkdown(opt, res, data);
  } catch (const std::exception& e) {  // a template/code mismatch (the unit tests render every piece)
    res.error = std::string("cannot write the report text: ") + e.what();
    return res;
  }
  const std::string werr = writeFileAtomic(res.markdownPath, md);
  if (!werr.empty()) res.error = werr;
  return res;
}

}  // namespace sightline
