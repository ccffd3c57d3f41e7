// sightline-cli process: run the perception pipeline over a folder or video.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/common/pose_file.hpp"
#include "stage_times.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/pipeline/pipeline.hpp"

namespace sightline::cli {
namespace {

void writeContacts(std::ofstream& csv, long long n, const Frame& frame, const FrameResult& r) {
  for (const auto& c : r.seg.contacts) {
    if (!c.hit) continue;
    char line[256];
    std::snprintf(line, sizeof line, "%lld,%s,%d,%d,%.4f,%.4f,%.4f,%.5f\n", n, frame.name.c_str(), c.column, c.row,
                  c.point.x_m, c.point.y_m, c.range_m(), c.bearing_rad());
    csv << line;
  }
}

// One line of diagnostics.jsonl: every detector's figures for the frame (the
// colour model's mean and whether it was kept, the region check, pair status...).
void writeDiagnostics(std::ofstream& out, long long n, const Frame& frame, const FrameResult& r) {
  nlohmann::json line{{"frame", n}, {"image", frame.name}};
  if (frame.odomPose) line["pose"] = {frame.odomPose->x_m, frame.odomPose->y_m, frame.odomPose->theta_rad};
  nlohmann::json det = nlohmann::json::object();
  for (const auto& [name, ev] : r.seg.evidence) det[name] = ev.diagnostics;
  line["detectors"] = std::move(det);
  if (!r.seg.geometry.empty()) line["geometry"] = r.seg.geometry;
  out << line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

// The pose of input position `pos` (poses are matched to the input's frames in order).
std::string attachPose(const std::vector<TimedPose>& poses, const std::string& file, long long pos, Frame& frame) {
  if (poses.empty()) return {};
  if (pos >= static_cast<long long>(poses.size()))
    return "poses file '" + file + "' ends at line " + std::to_string(poses.size() + 1) + ": no pose for frame " +
           std::to_string(pos) + " ('" + frame.name + "')";
  frame.odomPose = poses[pos].pose;
  return {};
}

int run(int argc, char** argv) {
  CLI::App app{"Detect obstacles in every frame of a folder or video: masks, floor contacts, timings", "process"};
  std::string cameraFile, input, out, floorModelFile, posesFile, groundLutFile, fourSpotFile;
  ParamArgs paramArgs;
  int threads = 1;
  bool diagnostics = false;
  app.add_option("--camera", cameraFile, "camera file (ROS camera_info YAML with a mount: map)")->required();
  app.add_option("--input", input, "image folder (sorted by name) or video file")->required();
  app.add_option("--out", out, "output folder")->required();
  addParamOptions(app, paramArgs);
  app.add_option("--floor-model", floorModelFile,
                 "starting colour floor model (from learn-floor); colour.adapt_rate = 0 keeps it fixed");
  app.add_option("--poses", posesFile,
                 "odometry per frame (poses.csv of `render`: frame,t_s,x_m,y_m,theta_rad; matched to frames in order)");
  app.add_option("--ground-lut", groundLutFile, "Clarke's lookup table (calibrate lut); sets ground.model=lut");
  app.add_option("--four-spot", fourSpotFile, "measured four-spot positions (JSON); sets ground.model=four_spot");
  app.add_option("--threads", threads,
                 "OpenCV worker threads (1 = one core, the figure the benchmark gives; 0 = OpenCV's default)")
      ->check(CLI::Range(0, 256));
  app.add_flag("--diagnostics", diagnostics,
               "also write diagnostics.jsonl: per frame, each detector's figures (colour model mean, kept, region check...)");
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  // One core by default: reproducible timings, comparable with BM_ProductPath (one thread too).
  cv::setNumThreads(threads == 0 ? -1 : threads);
  std::string err;
  const auto camera = loadCamera(cameraFile, err);
  if (!camera) return fail("process", err);
  if (!groundLutFile.empty() && !(err = useGroundLut(groundLutFile, camera->width, camera->height, paramArgs.sets)).empty())
    return fail("process", err);
  if (!fourSpotFile.empty() && !(err = useFourSpotFile(fourSpotFile, *camera, paramArgs.sets)).empty())
    return fail("process", err);
  ParamValues params;
  if (err = loadParams(paramArgs, params); !err.empty()) return fail("process", err);
  ColourFloorModel floorModel;
  if (!floorModelFile.empty() && !(err = floorModel.load(floorModelFile)).empty()) return fail("process", err);
  std::vector<TimedPose> poses;
  if (!posesFile.empty() && !(err = readPoseFile(posesFile, poses)).empty()) return fail("process", err);
  std::unique_ptr<FrameSource> src = openInput(input, err);
  if (!src) return fail("process", err);
  if (!poses.empty() && src->frameCount() > static_cast<long long>(poses.size()))
    return fail("process", "poses file '" + posesFile + "' has " + std::to_string(poses.size()) + " poses for " +
                               std::to_string(src->frameCount()) + " frames: line " +
                               std::to_string(poses.size() + 2) + " (frame " + std::to_string(poses.size()) +
                               ") is missing");
  if (err = makeDirs(out + "/masks"); !err.empty()) return fail("process", err);
  std::ofstream csv(out + "/contacts.csv");
  if (!csv) return fail("process", "cannot write '" + out + "/contacts.csv'");
  csv << "frame,image,column,row,x_m,y_m,range_m,bearing_rad\n";
  std::ofstream diag;
  if (diagnostics) {
    diag.open(out + "/diagnostics.jsonl");
    if (!diag) return fail("process", "cannot write '" + out + "/diagnostics.jsonl'");
  }

  Pipeline pipeline(*camera);
  if (floorModel.valid) pipeline.setFloorModel(floorModel);
  StageTimes stages;
  long long withPose = 0;
  FrameLoop loop;
  err = loop.run("process", *src, [&](Frame& frame) -> std::string {
    if (auto e = attachPose(poses, posesFile, loop.frames + loop.skipped, frame); !e.empty()) return e;
    withPose += frame.odomPose.has_value();
    std::string perr;
    auto r = pipeline.process(frame, params, &perr);
    if (!r) return perr + " (is --camera the right file for this input?)";
    if (!cv::imwrite(out + "/masks/" + frame.name + ".png", r->seg.obstacleMask))
      return "cannot write mask for '" + frame.name + "'";
    writeContacts(csv, loop.frames, frame, *r);
    if (diagnostics) writeDiagnostics(diag, loop.frames, frame, *r);
    stages.add(r->timings_ms);
    return {};
  });
  if (!err.empty()) return fail("process", err);
  if (loop.frames == 0) return fail("process", "no frame could be read from '" + input + "'");
  nlohmann::json summary{{"frames_processed", loop.frames}, {"frames_skipped", loop.skipped}, {"input", input}};
  if (!posesFile.empty()) summary["frames_with_pose"] = withPose;
  summary["median_ms"] = stages.medians();
  summary["threads"] = threads;
  summary["params"] = params.toJson()["values"];
  std::ofstream(out + "/summary.json") << summary.dump(2) << "\n";
  std::printf("processed %lld frames into %s (median total %.2f ms/frame)\n", loop.frames, out.c_str(),
              stages.median("total"));
  return 0;
}

Register reg({"process", "detect obstacles in a folder or video; masks, contacts.csv, summary.json", run});

}  // namespace
}  // namespace sightline::cli
