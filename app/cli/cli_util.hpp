#pragma once
#include <cstdio>
// Helpers shared by the CLI subcommands: progress, errors, and the steps every
// batch command repeats (parameters from preset + --set, camera file, scenario,
// input source, the frame loop).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sightline/common/frame_source.hpp"
#include "sightline/common/params.hpp"
#include "sightline/geometry/camera_model.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::cli {

// "render 12/100" on stderr, overwritten in place when stderr is a terminal.
class Progress {
 public:
  Progress(std::string label, long long total);
  void update(long long done);
  void finish();

 private:
  std::string label_;
  long long total_;
  bool tty_;
  double lastPrint_ = 0;
};

// Creates dir and parents; error message or "".
std::string makeDirs(const std::string& dir);
// One line "sightline-cli <cmd>: error: <msg>" on stderr; returns exit code 1.
int fail(const std::string& cmd, const std::string& msg);
// One line "sightline-cli <cmd>: warning: <msg>" on stderr.
void warn(const std::string& cmd, const std::string& msg);
// Parses argv into app; returns -1 to go on, else the exit code (--help: 0).
int parseArgs(CLI::App& app, int argc, char** argv);

// --preset FILE and --set key=value (repeatable).
struct ParamArgs {
  std::string preset;
  std::vector<std::string> sets;
};
void addParamOptions(CLI::App& app, ParamArgs& args);
// The built-in defaults, then the preset, then each --set in order; "" or the message.
std::string loadParams(const ParamArgs& args, ParamValues& params);

// A camera file (ROS camera_info YAML with a mount: map); nullopt and the message on error.
std::optional<CameraModel> loadCamera(const std::string& file, std::string& error);

// --ground-lut FILE: loads Clarke's lookup table (calibrate lut), checks it is
// for width x height images, makes it the table of ground.model=lut and adds
// that assignment; "" or the message.
std::string useGroundLut(const std::string& file, int width, int height, std::vector<std::string>& assignments);

// --four-spot FILE: loads measured four-spot positions (four_spot_file.hpp),
// checks they define Li's lines for this camera, makes them the calibration of
// ground.model=four_spot and adds that assignment; "" or the message.
std::string useFourSpotFile(const std::string& file, const CameraModel& camera, std::vector<std::string>& assignments);

// --scenario NAME|FILE (required) and its loading.
void addScenarioOption(CLI::App& app, std::string& scenario);
std::optional<sim::Scenario> loadScenario(const std::string& nameOrFile, std::string& error);
// `assisted:SEED` (the closed-loop report's assisted rooms, eval::assistedScenario)
// written to a temporary scenario file: `scenario` becomes its path, `tempFile`
// holds it for the caller to remove. Other names are left alone. "" or the error.
std::string materialiseAssisted(std::string& scenario, std::string& tempFile);
// A temporary file removed whichever way its scope is left.
struct RemoveOnExit {
  std::string path;
  ~RemoveOnExit() { if (!path.empty()) std::remove(path.c_str()); }
};

// An image folder (sorted by name) or a video file; nullptr and the message on error.
std::unique_ptr<FrameSource> openInput(const std::string& input, std::string& error);

// The batch frame loop: every frame of `src` in order to `onFrame`, which
// returns "" or an error that ends the loop (returned). Unreadable inputs are
// warned about and counted in `skipped`; `frames` counts frames handed on, so
// during a call `frames + skipped` is the current frame's position in the input.
struct FrameLoop {
  long long frames = 0, skipped = 0;
  std::string run(const std::string& cmd, FrameSource& src, const std::function<std::string(Frame&)>& onFrame);
};

}  // namespace sightline::cli
