// sightline-cli calibrate: dispatch to intrinsics / mount / lut
// (cmd_calibrate_intrinsics.cpp, cmd_calibrate_mount.cpp, cmd_calibrate_lut.cpp).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "calibrate_cmds.hpp"
#include "cli_util.hpp"
#include "command.hpp"

namespace sightline::cli {

namespace {

int run(int argc, char** argv) {
  const auto usage = [] {
    std::printf("Usage: sightline-cli calibrate <intrinsics|mount|lut> [options]   (... <what> --help)\n"
                "  intrinsics  chessboard or ChArUco views -> camera file (fx, fy, cx, cy, distortion)\n"
                "  mount       a chessboard flat on the floor at a known place -> the camera's mount\n"
                "  lut         a calibrated camera -> Clarke's pixel-to-floor lookup table\n");
  };
  if (argc < 2) return usage(), 2;
  const std::string what = argv[1];
  if (what == "--help" || what == "-h") return usage(), 0;
  if (what == "intrinsics") return calibrateIntrinsics(argc - 1, argv + 1);
  if (what == "mount") return calibrateMount(argc - 1, argv + 1);
  if (what == "lut") return calibrateLut(argc - 1, argv + 1);
  std::fprintf(stderr, "sightline-cli calibrate: error: unknown calibration '%s' (intrinsics, mount or lut)\n",
               what.c_str());
  return 2;
}

Register reg({"calibrate", "calibrate the camera: intrinsics, mount, ground lookup table", run});

}  // namespace
}  // namespace sightline::cli
