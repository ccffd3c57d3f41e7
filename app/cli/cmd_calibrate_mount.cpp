// sightline-cli calibrate mount: a chessboard flat on the floor at a known
// place -> the camera file with its mount (height, pitch, roll, yaw, x, y).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <regex>

#include "calibrate_cmds.hpp"
#include "cli_util.hpp"
#include "sightline/calib/mount.hpp"

namespace sightline::cli {
namespace {

bool parseCentre(const std::string& text, calib::BoardPlacement& place) {
  static const std::regex re(R"(\s*(-?[0-9]*\.?[0-9]+)\s*,\s*(-?[0-9]*\.?[0-9]+)\s*)");
  std::smatch m;
  if (!std::regex_match(text, m, re)) return false;
  place.centre_x_m = std::stod(m[1]);
  place.centre_y_m = std::stod(m[2]);
  return true;
}

}  // namespace

int calibrateMount(int argc, char** argv) {
  CLI::App app{"The camera's mount from a chessboard lying flat on the floor at a known place", "calibrate mount"};
  std::string cameraFile, input, boardText, centreText, out;
  calib::BoardPlacement place;
  app.add_option("--camera", cameraFile, "camera file with the intrinsics (from `calibrate intrinsics`)")->required();
  app.add_option("--input", input, "image (or folder / video of the same placement) showing the board")->required();
  app.add_option("--board", boardText, "chessboard:COLSxROWS:SQUARE_M (inner corners, square side in metres)")
      ->required();
  app.add_option("--board-centre", centreText, "board centre X,Y in the robot frame, metres (x forward, y left)")
      ->required();
  app.add_option("--board-yaw", place.yaw_deg, "board's long side turned from the robot's y axis, deg (CCW)")
      ->check(CLI::Range(-180.0, 180.0));
  app.add_option("--out", out, "camera file to write (replaced only when the mount is found)")->required();
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  const char* cmd = "calibrate mount";
  std::string err;
  const auto board = calib::parseBoardSpec(boardText, err);
  if (!board) return fail(cmd, err);
  if (!parseCentre(centreText, place)) return fail(cmd, "--board-centre '" + centreText + "' is not X,Y in metres");
  auto camera = loadCamera(cameraFile, err);
  if (!camera) return fail(cmd, err);
  std::vector<std::vector<cv::Point2f>> views;
  int images = 0;
  err = forEachInputImage(input, [&](const std::string& n, const cv::Mat& img) {
    ++images;
    if (img.empty()) return warn(cmd, "'" + n + "' could not be read; skipped");
    if (img.cols != camera->width || img.rows != camera->height)
      return warn(cmd, "'" + n + "' is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                           " but the camera file is " + std::to_string(camera->width) + "x" +
                           std::to_string(camera->height) + "; skipped");
    const auto corners = calib::findBoard(img, *board, calib::BoardDetector::SectorBased);
    if (!corners) return warn(cmd, "no " + boardText + " board found in '" + n + "'; skipped");
    views.push_back(*corners);
  });
  if (!err.empty()) return fail(cmd, err);
  if (views.empty())
    return fail(cmd, "no " + boardText + " board found in any of the " + std::to_string(images) + " image(s) of '" +
                         input + "'");
  calib::MountResult res;
  if (!calib::calibrateMount(*camera, *board, place, views, res, err)) return fail(cmd, err);
  const Mount& m = res.mount;
  std::printf("mount from %d view(s): height %.4f m, pitch %.3f deg, roll %.3f deg, yaw %.3f deg, x %.4f m, "
              "y %.4f m; reprojection RMS %.3f px\n",
              res.views, m.height_m, m.pitch_deg, m.roll_deg, m.yaw_deg, m.x_m, m.y_m, res.rms_px);
  if (res.rms_px > 2.0)
    warn(cmd, "the reprojection error is large: check --board-centre, --board-yaw and the camera's intrinsics");
  if (!(m.height_m > 0.01 && m.height_m < 5.0))
    return fail(cmd, "the measured camera height " + std::to_string(m.height_m) +
                         " m is implausible; check --board-centre and the board's square size");
  camera->mount = m;
  if (err = writeCameraFile(out, *camera); !err.empty()) return fail(cmd, err);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

}  // namespace sightline::cli
