// sightline-cli calibrate intrinsics: chessboard or ChArUco views from a
// folder, a video or a live camera -> camera_info YAML.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "calibrate_cmds.hpp"
#include "cli_util.hpp"
#include "sightline/calib/intrinsics.hpp"
#include "sightline/calib/view_capture.hpp"

namespace sightline::cli {

namespace {
void printView(const calib::ViewRecord& v) {
  if (v.verdict == calib::ViewVerdict::NoBoard || v.verdict == calib::ViewVerdict::Unreadable ||
      v.verdict == calib::ViewVerdict::WrongSize) {
    std::printf("view %-24s %s\n", v.name.c_str(), calib::toString(v.verdict));
    return;
  }
  std::printf("view %-24s %-30s edge %.2f px  x %.2f y %.2f size %.2f skew %.2f  %zu corners\n", v.name.c_str(),
              calib::toString(v.verdict), v.edgeWidth_px, v.params.x, v.params.y, v.params.size, v.params.skew,
              v.corners.size());
}

// Coverage, calibration, per-view errors, the camera file (only on success).
int writeIntrinsics(const char* cmd, const calib::IntrinsicsCalibrator& cal, const std::string& name,
                    const std::string& context, const std::string& out) {
  const calib::Coverage c = cal.coverage();
  std::printf("coverage (1 = the span ROS camera_calibration asks for): x %.2f  y %.2f  size %.2f  skew %.2f\n", c.x,
              c.y, c.size, c.skew);
  calib::IntrinsicsResult res;
  std::string err;
  if (!cal.calibrate(name, res, err)) return fail(cmd, err + " ('" + context + "')");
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
}  // namespace

int calibrateIntrinsics(int argc, char** argv) {
  CLI::App app{"Intrinsic calibration from chessboard or ChArUco views: writes a camera file "
               "(camera_info YAML, plumb_bob)",
               "calibrate intrinsics"};
  std::string input, boardText, out, name = "sightline_camera";
  calib::IntrinsicsOptions opt;
  calib::CaptureOptions cap;
  cap.maxViews = -1, cap.timeout_s = -1;  // defaults depend on the input
  app.add_option("--input", input, "image folder (sorted by name), video file, one image, or camera:N")->required();
  app.add_option("--board", boardText,
                 "chessboard:COLSxROWS:SQUARE_M (inner corners) or charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT "
                 "(squares; sides in metres)")
      ->required();
  app.add_option("--out", out, "camera file to write (replaced only when calibration succeeds)")->required();
  app.add_option("--camera-name", name, "camera_name written in the file");
  app.add_option("--max-edge-px", opt.maxEdgeWidth_px, "refuse views whose board edges are wider (blurred), px")
      ->check(CLI::Range(0.5, 50.0));
  app.add_option("--min-views", opt.minViews, "fewest usable views to calibrate from")->check(CLI::Range(3, 1000));
  app.add_option("--views", cap.maxViews, "stop once this many views are kept (camera default 20, files: all)")
      ->check(CLI::Range(1, 10000));
  app.add_option("--timeout-s", cap.timeout_s, "stop capturing after this long (camera default 120, files: none)")
      ->check(CLI::Range(0.1, 86400.0));
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  const char* cmd = "calibrate intrinsics";
  std::string err;
  const auto board = calib::parseBoardSpec(boardText, err, calib::BoardKinds::Any);
  if (!board) return fail(cmd, err);
  auto src = openCalibrationInput(input, err);
  if (!src) return fail(cmd, err);
  const bool live = src->isLive();
  if (cap.maxViews < 0) cap.maxViews = live ? 20 : 0;
  if (cap.timeout_s < 0) cap.timeout_s = live ? 120 : 0;
  cap.recordRefused = !live;  // a camera's refused frames are counted, not listed
  if (live)
    std::printf("capturing from %s: hold the board at varied places, distances and tilts (up to %d views, %.0f s)\n",
                src->description().c_str(), cap.maxViews, cap.timeout_s);
  calib::IntrinsicsCalibrator cal(*board, opt);
  const calib::CaptureSummary sum = calib::captureViews(*src, cal, cap, [&](const calib::ViewRecord& v) {
    if (!live || v.verdict == calib::ViewVerdict::Kept) printView(v);
  });
  if (sum.frames == 0)
    return fail(cmd, "no image in '" + input + "'" + (sum.sourceError.empty() ? "" : ": " + sum.sourceError));
  using V = calib::ViewVerdict;
  std::printf("%lld image(s), %s: kept %lld, no board %lld, blurred %lld, near-duplicate %lld, other size %lld, "
              "unreadable %lld\n",
              sum.frames, calib::toString(sum.end), sum.count(V::Kept), sum.count(V::NoBoard), sum.count(V::Blurred),
              sum.count(V::Duplicate), sum.count(V::WrongSize), sum.count(V::Unreadable));
  if (sum.end == calib::CaptureEnd::SourceFailed) warn(cmd, sum.sourceError);
  return writeIntrinsics(cmd, cal, name, boardText + "' in '" + input, out);
}

}  // namespace sightline::cli
