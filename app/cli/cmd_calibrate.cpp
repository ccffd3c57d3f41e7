// sightline-cli calibrate: dispatch to intrinsics / mount / lut, and the
// intrinsics subcommand (chessboard views -> camera_info YAML).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "calibrate_cmds.hpp"
#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/calib/intrinsics.hpp"

namespace sightline::cli {

std::string forEachInputImage(const std::string& input,
                              const std::function<void(const std::string&, const cv::Mat&)>& onImage) {
  std::error_code ec;
  const std::filesystem::path p(input);
  if (!std::filesystem::exists(p, ec)) return "input '" + input + "' does not exist";
  if (!std::filesystem::is_directory(p, ec) && cv::haveImageReader(input)) {
    onImage(p.stem().string(), cv::imread(input, cv::IMREAD_COLOR));
    return {};
  }
  std::string err;
  auto src = openInput(input, err);
  if (!src) return err;
  long long n = 0;
  while (!src->finished()) {
    std::string ferr;
    auto f = src->next(ferr);
    if (f) {
      onImage(f->name, f->image);
    } else if (!ferr.empty()) {  // "cannot read image 'PATH' ...": named by its file
      const size_t a = ferr.find('\''), b = ferr.rfind('\'');
      onImage(a < b ? std::filesystem::path(ferr.substr(a + 1, b - a - 1)).stem().string() : "input " + std::to_string(n),
              cv::Mat());
    }
    ++n;
  }
  return {};
}

int calibrateIntrinsics(int argc, char** argv) {
  CLI::App app{"Intrinsic calibration from chessboard or ChArUco views: writes a camera file "
               "(camera_info YAML, plumb_bob)",
               "calibrate intrinsics"};
  std::string input, boardText, out, name = "sightline_camera";
  calib::IntrinsicsOptions opt;
  app.add_option("--input", input, "image folder (sorted by name), video file or one image")->required();
  app.add_option("--board", boardText,
                 "chessboard:COLSxROWS:SQUARE_M (inner corners) or charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT "
                 "(squares; sides in metres)")
      ->required();
  app.add_option("--out", out, "camera file to write (replaced only when calibration succeeds)")->required();
  app.add_option("--camera-name", name, "camera_name written in the file");
  app.add_option("--max-edge-px", opt.maxEdgeWidth_px, "refuse views whose board edges are wider (blurred), px")
      ->check(CLI::Range(0.5, 50.0));
  app.add_option("--min-views", opt.minViews, "fewest usable views to calibrate from")->check(CLI::Range(3, 1000));
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  const char* cmd = "calibrate intrinsics";
  std::string err;
  const auto board = calib::parseBoardSpec(boardText, err, calib::BoardKinds::Any);
  if (!board) return fail(cmd, err);
  calib::IntrinsicsCalibrator cal(*board, opt);
  err = forEachInputImage(input, [&](const std::string& n, const cv::Mat& img) {
    const calib::ViewRecord& v = cal.addView(n, img);
    if (v.verdict == calib::ViewVerdict::NoBoard || v.verdict == calib::ViewVerdict::Unreadable ||
        v.verdict == calib::ViewVerdict::WrongSize) {
      std::printf("view %-24s %s\n", n.c_str(), calib::toString(v.verdict));
      return;
    }
    std::printf("view %-24s %-30s edge %.2f px  x %.2f y %.2f size %.2f skew %.2f\n", n.c_str(),
                calib::toString(v.verdict), v.edgeWidth_px, v.params.x, v.params.y, v.params.size, v.params.skew);
  });
  if (!err.empty()) return fail(cmd, err);
  if (cal.views().empty()) return fail(cmd, "no image in '" + input + "'");
  const calib::Coverage c = cal.coverage();
  std::printf("coverage (1 = the span ROS camera_calibration asks for): x %.2f  y %.2f  size %.2f  skew %.2f\n", c.x,
              c.y, c.size, c.skew);
  calib::IntrinsicsResult res;
  if (!cal.calibrate(name, res, err)) return fail(cmd, err + " ('" + boardText + "' in '" + input + "')");
  for (size_t i = 0; i < res.viewNames.size(); ++i)
    std::printf("reprojection %-24s %.3f px\n", res.viewNames[i].c_str(), res.viewRms_px[i]);
  const CameraModel& k = res.camera;
  std::printf("RMS %.3f px over %zu views; fx %.2f fy %.2f cx %.2f cy %.2f; k1 %.4f k2 %.4f p1 %.5f p2 %.5f k3 %.4f\n",
              res.rms_px, res.viewNames.size(), k.fx, k.fy, k.cx, k.cy, k.dist[0], k.dist[1], k.dist[2], k.dist[3],
              k.dist[4]);
  if (c.x < 0.5 || c.y < 0.5 || c.size < 0.5 || c.skew < 0.5)
    warn(cmd, "coverage is thin; views across the image, near and far, and tilted give a better calibration");
  if (err = writeCameraFile(out, k); !err.empty()) return fail(cmd, err);
  std::printf("wrote %s (mount: defaults; measure it with `calibrate mount`)\n", out.c_str());
  return 0;
}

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
