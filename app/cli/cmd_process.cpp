// sightline-cli process: run the perception pipeline over a folder or video.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/pipeline/pipeline.hpp"

namespace sightline::cli {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

int run(int argc, char** argv) {
  CLI::App app{"Detect obstacles in every frame of a folder or video: masks, floor contacts, timings", "process"};
  std::string cameraFile, input, out, preset, floorModelFile;
  std::vector<std::string> sets;
  app.add_option("--camera", cameraFile, "camera file (ROS camera_info YAML with a mount: map)")->required();
  app.add_option("--input", input, "image folder (sorted by name) or video file")->required();
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--preset", preset, "parameter preset (JSON)");
  app.add_option("--set", sets, "override a parameter: key=value (repeatable)");
  app.add_option("--floor-model", floorModelFile,
                 "starting colour floor model (from learn-floor); colour.adapt_rate = 0 keeps it fixed");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const auto cam = readCameraFile(cameraFile);
  if (!cam.camera) return fail("process", cam.error);
  ParamValues params(&builtinParamTable());
  if (!preset.empty()) {
    const std::string err = params.loadPreset(preset);
    if (!err.empty()) return fail("process", err);
  }
  for (const auto& s : sets) {
    const std::string err = params.applyAssignment(s);
    if (!err.empty()) return fail("process", "--set " + s + ": " + err);
  }
  ColourFloorModel floorModel;
  if (!floorModelFile.empty()) {
    const std::string err = floorModel.load(floorModelFile);
    if (!err.empty()) return fail("process", err);
  }
  std::string err;
  std::error_code ec;
  std::unique_ptr<FrameSource> src = std::filesystem::is_directory(input, ec) ? openImageFolder(input, err)
                                                                               : openVideoFile(input, err);
  if (!src) return fail("process", err);
  err = makeDirs(out + "/masks");
  if (!err.empty()) return fail("process", err);
  std::ofstream csv(out + "/contacts.csv");
  if (!csv) return fail("process", "cannot write '" + out + "/contacts.csv'");
  csv << "frame,image,column,row,x_m,y_m,range_m,bearing_rad\n";

  Pipeline pipeline(*cam.camera);
  if (floorModel.valid) pipeline.setFloorModel(floorModel);
  std::map<std::string, std::vector<double>> stageMs;
  std::vector<std::string> stageOrder;
  Progress progress("process", src->frameCount());
  long long n = 0, skipped = 0;
  for (;;) {
    std::string ferr;
    auto frame = src->next(ferr);
    if (!ferr.empty()) {
      std::fprintf(stderr, "sightline-cli process: warning: %s\n", ferr.c_str());
      ++skipped;
    }
    if (!frame) {
      if (src->finished()) break;
      continue;  // an unreadable input was skipped (warned above)
    }
    std::string perr;
    auto r = pipeline.process(*frame, params, &perr);
    if (!r) return fail("process", perr + " (is --camera the right file for this input?)");
    if (!cv::imwrite(out + "/masks/" + frame->name + ".png", r->seg.obstacleMask))
      return fail("process", "cannot write mask for '" + frame->name + "'");
    for (const auto& c : r->seg.contacts) {
      if (!c.hit) continue;
      char line[256];
      std::snprintf(line, sizeof line, "%lld,%s,%d,%d,%.4f,%.4f,%.4f,%.5f\n", n, frame->name.c_str(), c.column, c.row,
                    c.point.x_m, c.point.y_m, c.range_m(), c.bearing_rad());
      csv << line;
    }
    for (const auto& [stage, ms] : r->timings_ms) {
      if (!stageMs.count(stage)) stageOrder.push_back(stage);
      stageMs[stage].push_back(ms);
    }
    ++n;
    progress.update(n);
  }
  progress.finish();
  if (n == 0) return fail("process", "no frame could be read from '" + input + "'");
  nlohmann::json summary;
  summary["frames_processed"] = n;
  summary["frames_skipped"] = skipped;
  summary["input"] = input;
  nlohmann::json med = nlohmann::json::object();
  for (const auto& s : stageOrder) med[s] = median(stageMs[s]);
  summary["median_ms"] = med;
  summary["params"] = params.toJson()["values"];
  std::ofstream(out + "/summary.json") << summary.dump(2) << "\n";
  std::printf("processed %lld frames into %s (median total %.2f ms/frame)\n", n, out.c_str(),
              median(stageMs["total"]));
  return 0;
}

Register reg({"process", "detect obstacles in a folder or video; masks, contacts.csv, summary.json", run});

}  // namespace
}  // namespace sightline::cli
