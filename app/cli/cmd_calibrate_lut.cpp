// sightline-cli calibrate lut: Clarke's direct pixel -> floor lookup table
// (seed 003 ch. 4) from a calibrated camera, or from views of a chessboard
// laid on the floor at known places (no camera model), for `ground.model = lut`.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "calibrate_cmds.hpp"
#include "cli_util.hpp"
#include "sightline/calib/lut_from_boards.hpp"
#include "sightline/geometry/ground_lut.hpp"

namespace sightline::cli {
namespace {

// placements CSV: image,centre_x_m,centre_y_m[,yaw_deg] (a header line allowed;
// image paths relative to the CSV's folder).
std::string readBoardViews(const std::string& csv, const calib::BoardSpec& board, std::vector<calib::FloorBoardView>& views,
                           cv::Size& size) {
  std::ifstream in(csv);
  if (!in) return "cannot open placements file '" + csv + "'";
  const std::filesystem::path dir = std::filesystem::path(csv).parent_path();
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || (n == 1 && line.rfind("image,", 0) == 0)) continue;  // the header
    std::stringstream ss(line);
    std::string file, f;
    std::vector<double> v;
    std::getline(ss, file, ',');
    try {
      while (std::getline(ss, f, ',')) v.push_back(std::stod(f));
    } catch (const std::exception&) {
      v.clear();
    }
    const std::string where = csv + " line " + std::to_string(n);
    if (v.size() < 2 || v.size() > 3) return where + ": expected image,centre_x_m,centre_y_m[,yaw_deg]";
    const std::string path = (dir / file).string();
    const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (img.empty()) return where + ": cannot read image '" + path + "'";
    if (size.empty()) size = img.size();
    if (img.size() != size) return where + ": '" + path + "' is not the size of the first image";
    const auto corners = calib::findBoard(img, board, calib::BoardDetector::SectorBased);
    if (!corners) return where + ": no board found in '" + path + "'";
    views.push_back({*corners, {v[0], v[1], v.size() == 3 ? v[2] : 0.0}});
  }
  if (views.empty()) return "placements file '" + csv + "' lists no image";
  return {};
}

}  // namespace

int calibrateLut(int argc, char** argv) {
  CLI::App app{"Clarke's direct lookup table (pixel -> floor x, y) from a calibrated camera or floor boards",
               "calibrate lut"};
  std::string cameraFile, boardsFile, boardText, out;
  int step_px = 8;
  double maxRange_m = 5.0;
  auto* cam = app.add_option("--camera", cameraFile, "camera file with intrinsics and mount (calibrate intrinsics + mount)");
  auto* boards = app.add_option("--boards", boardsFile,
                                "placements CSV: image,centre_x_m,centre_y_m[,yaw_deg] of a floor board per image");
  cam->excludes(boards);
  app.add_option("--board", boardText, "chessboard:COLSxROWS:SQUARE_M (with --boards)");
  app.add_option("--out", out, "lookup table to write (JSON, docs/calibration.md)")->required();
  app.add_option("--step-px", step_px, "pixels between table nodes")->check(CLI::Range(1, 64));
  app.add_option("--max-range-m", maxRange_m, "with --camera: nodes farther than this are left invalid (0 = no limit)")
      ->check(CLI::Range(0.0, 1000.0));
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  const char* cmd = "calibrate lut";
  std::string err;
  GroundLut lut;
  if (!boardsFile.empty()) {
    const auto board = calib::parseBoardSpec(boardText, err);
    if (!board) return fail(cmd, boardText.empty() ? "--boards needs --board chessboard:COLSxROWS:SQUARE_M" : err);
    std::vector<calib::FloorBoardView> views;
    cv::Size size;
    if (err = readBoardViews(boardsFile, *board, views, size); !err.empty()) return fail(cmd, err);
    lut = calib::groundLutFromBoards(views, *board, size, step_px);
    lut.source = "floor boards of '" + boardsFile + "'";
  } else {
    if (cameraFile.empty()) return fail(cmd, "give --camera FILE or --boards CSV --board SPEC");
    const auto camera = loadCamera(cameraFile, err);
    if (!camera) return fail(cmd, err);
    lut = groundLutFromCamera(*camera, step_px, maxRange_m);
    lut.source = "camera file '" + cameraFile + "'";
  }
  size_t valid = 0;
  double far = 0;
  for (size_t i = 0; i < lut.x_m.size(); ++i) {
    if (std::isnan(lut.x_m[i])) continue;
    ++valid;
    far = std::max(far, std::hypot(lut.x_m[i], lut.y_m[i]));
  }
  if (valid == 0)
    return fail(cmd, "the table would hold no floor point (" + lut.source +
                         "; with --camera check its mount: height and pitch)");
  if (err = writeGroundLut(out, lut); !err.empty()) return fail(cmd, err);
  std::printf("wrote %s: %dx%d nodes every %d px for %dx%d images, %zu nodes see the floor (up to %.2f m)\n",
              out.c_str(), lut.nodeCols, lut.nodeRows, step_px, lut.imageWidth, lut.imageHeight, valid, far);
  return 0;
}

}  // namespace sightline::cli
