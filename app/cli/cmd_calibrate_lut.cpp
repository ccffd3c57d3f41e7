// sightline-cli calibrate lut: Clarke's direct pixel -> floor lookup table
// (seed 003 ch. 4) from a calibrated camera, for `ground.model = lut`.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "calibrate_cmds.hpp"
#include "cli_util.hpp"
#include "sightline/geometry/ground_lut.hpp"

namespace sightline::cli {

int calibrateLut(int argc, char** argv) {
  CLI::App app{"Clarke's direct lookup table (pixel -> floor x, y) from a calibrated camera", "calibrate lut"};
  std::string cameraFile, out;
  int step_px = 8;
  double maxRange_m = 5.0;
  app.add_option("--camera", cameraFile, "camera file with intrinsics and mount (calibrate intrinsics + mount)")
      ->required();
  app.add_option("--out", out, "lookup table to write (JSON, docs/calibration.md)")->required();
  app.add_option("--step-px", step_px, "pixels between table nodes")->check(CLI::Range(1, 64));
  app.add_option("--max-range-m", maxRange_m, "nodes farther than this are left invalid (0 = no limit)")
      ->check(CLI::Range(0.0, 1000.0));
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  const char* cmd = "calibrate lut";
  std::string err;
  const auto camera = loadCamera(cameraFile, err);
  if (!camera) return fail(cmd, err);
  GroundLut lut = groundLutFromCamera(*camera, step_px, maxRange_m);
  lut.source = "camera file '" + cameraFile + "'";
  size_t valid = 0;
  double far = 0;
  for (size_t i = 0; i < lut.x_m.size(); ++i) {
    if (std::isnan(lut.x_m[i])) continue;
    ++valid;
    far = std::max(far, std::hypot(lut.x_m[i], lut.y_m[i]));
  }
  if (valid == 0)
    return fail(cmd, "the camera in '" + cameraFile + "' sees no floor within " + std::to_string(maxRange_m) +
                         " m (check its mount: height and pitch)");
  if (err = writeGroundLut(out, lut); !err.empty()) return fail(cmd, err);
  std::printf("wrote %s: %dx%d nodes every %d px for %dx%d images, %zu nodes see the floor (up to %.2f m)\n",
              out.c_str(), lut.nodeCols, lut.nodeRows, step_px, lut.imageWidth, lut.imageHeight, valid, far);
  return 0;
}

}  // namespace sightline::cli
