#include "cli_util.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "sightline/common/types.hpp"
#include "sightline/eval/closed_loop_report.hpp"
#include "sightline/geometry/four_spot_file.hpp"
#include "sightline/geometry/ground_model.hpp"
#include "sightline/pipeline/frame_source.hpp"
#include "sightline/pipeline/pipeline.hpp"

namespace sightline::cli {

Progress::Progress(std::string label, long long total)
    : label_(std::move(label)), total_(total), tty_(isatty(fileno(stderr)) != 0) {}

void Progress::update(long long done) {
  const double now = monotonicSeconds();
  if (!tty_ || now - lastPrint_ < 0.1) return;
  lastPrint_ = now;
  if (total_ > 0)
    std::fprintf(stderr, "\r%s %lld/%lld (%.0f%%)", label_.c_str(), done, total_, 100.0 * done / total_);
  else
    std::fprintf(stderr, "\r%s %lld", label_.c_str(), done);
  std::fflush(stderr);
}

void Progress::finish() {
  if (tty_) std::fprintf(stderr, "\r\033[K");
}

std::string makeDirs(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "cannot create folder '" + dir + "': " + ec.message();
  return {};
}

int fail(const std::string& cmd, const std::string& msg) {
  std::fprintf(stderr, "sightline-cli %s: error: %s\n", cmd.c_str(), msg.c_str());
  return 1;
}

void warn(const std::string& cmd, const std::string& msg) {
  std::fprintf(stderr, "sightline-cli %s: warning: %s\n", cmd.c_str(), msg.c_str());
}

int parseArgs(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return -1;
}

void addParamOptions(CLI::App& app, ParamArgs& args) {
  app.add_option("--preset", args.preset, "parameter preset (JSON)");
  app.add_option("--set", args.sets, "override a parameter: key=value (repeatable)");
}

std::string loadParams(const ParamArgs& args, ParamValues& params) {
  params = ParamValues(&builtinParamTable());
  if (!args.preset.empty()) {
    const std::string err = params.loadPreset(args.preset);
    if (!err.empty()) return err;
  }
  for (const auto& s : args.sets) {
    const std::string err = params.applyAssignment(s);
    if (!err.empty()) return "--set " + s + ": " + err;
  }
  return {};
}

std::optional<CameraModel> loadCamera(const std::string& file, std::string& error) {
  auto cam = readCameraFile(file);
  if (!cam.camera) error = cam.error;
  return cam.camera;
}

std::string useGroundLut(const std::string& file, int width, int height, std::vector<std::string>& assignments) {
  std::string err;
  auto lut = readGroundLut(file, err);
  if (!lut) return err;
  if (lut->imageWidth != width || lut->imageHeight != height)
    return "ground lookup table '" + file + "' is for " + std::to_string(lut->imageWidth) + "x" +
           std::to_string(lut->imageHeight) + " images but the camera is " + std::to_string(width) + "x" +
           std::to_string(height) + " (make it with `calibrate lut --camera` for this camera)";
  setGroundLut(std::make_shared<GroundLut>(std::move(*lut)));
  assignments.push_back("ground.model=lut");
  return {};
}

std::string useFourSpotFile(const std::string& file, const CameraModel& camera, std::vector<std::string>& assignments) {
  std::string err;
  auto cal = readFourSpotCalibration(file, err);
  if (!cal) return err;
  try {
    FourSpotGroundModel check(camera, *cal);  // the size and the lines, before any frame
  } catch (const std::invalid_argument& e) {
    return file + ": " + e.what();
  }
  setFourSpotCalibration(std::make_shared<FourSpotCalibration>(std::move(*cal)));
  assignments.push_back("ground.model=four_spot");
  return {};
}

void addScenarioOption(CLI::App& app, std::string& scenario) {
  app.add_option("--scenario", scenario, "built-in scenario name or JSON scenario file")->required();
}

std::string materialiseAssisted(std::string& scenario, std::string& tempFile) {
  const std::string prefix = "assisted:";
  if (scenario.rfind(prefix, 0) != 0) return "";
  const std::string digits = scenario.substr(prefix.size());
  if (digits.empty() || digits.size() > 12 || digits.find_first_not_of("0123456789") != std::string::npos)
    return "'" + scenario + "': assisted:SEED needs a whole number seed (the report's run i is " +
           std::to_string(eval::kAssistedFirstSeed) + " + i)";
  std::string err;
  const auto sc = eval::assistedScenario(std::stoull(digits), err);
  if (!sc) return err;
  tempFile = (std::filesystem::temp_directory_path() /
              ("sightline_" + std::to_string(::getpid()) + "_assisted_" + digits + ".json")).string();
  std::ofstream f(tempFile);
  f << sim::scenarioToJson(*sc);
  if (!f.flush()) return "cannot write the scenario file '" + tempFile + "'";
  scenario = tempFile;
  return "";
}

std::optional<sim::Scenario> loadScenario(const std::string& nameOrFile, std::string& error) {
  return sim::loadScenario(nameOrFile, error);
}

std::unique_ptr<FrameSource> openInput(const std::string& input, std::string& error) {
  std::error_code ec;
  return std::filesystem::is_directory(input, ec) ? openImageFolder(input, error) : openVideoFile(input, error);
}

std::string FrameLoop::run(const std::string& cmd, FrameSource& src,
                           const std::function<std::string(Frame&)>& onFrame) {
  Progress progress(cmd, src.frameCount());
  for (;;) {
    std::string ferr;
    auto frame = src.next(ferr);
    if (!ferr.empty()) {
      warn(cmd, ferr);
      ++skipped;
    }
    if (!frame) {
      if (src.finished()) break;
      continue;  // an unreadable input was skipped (warned above)
    }
    const std::string err = onFrame(*frame);
    if (!err.empty()) {
      progress.finish();
      return err;
    }
    progress.update(++frames);
  }
  progress.finish();
  return {};
}

}  // namespace sightline::cli
