// sightline-cli learn-floor: learn Clarke's floor colour model (seed 003 ch. 5,
// per-pixel and single) from images of floor only, for `process --floor-model`.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/geometry/ground_model.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/pipeline/frame_source.hpp"
#include "sightline/pipeline/pipeline.hpp"

namespace sightline::cli {
namespace {

std::string sizeText(const cv::Size& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

int run(int argc, char** argv) {
  CLI::App app{"Learn the floor colour model (Clarke ch. 5) from images of floor only; the region option says "
               "which part of every image is floor (Clarke: the lower half)",
               "learn-floor"};
  std::string input, out, space = "rgb", regionName = "bottom_band", cameraFile;
  double fraction = 0.5, minModeWeight = 0.05;
  int modes = 1, maxImages = 100;
  app.add_option("--input", input, "image folder (sorted by name) or video file of floor views")->required();
  app.add_option("--out", out, "model file to write (OpenCV FileStorage: .yml, .yaml or .json)")->required();
  app.add_option("--space", space, "colour space: rgb or hs")->check(CLI::IsMember({"rgb", "hs"}));
  app.add_option("--region", regionName,
                 "part of each image that is floor: all, bottom_band or trapezoid (as colour.region)")
      ->check(CLI::IsMember({"all", "bottom_band", "trapezoid"}));
  app.add_option("--fraction", fraction, "height of the bottom band / trapezoid as a fraction of the image (0.5)")
      ->check(CLI::Range(0.02, 1.0));
  app.add_option("--camera", cameraFile,
                 "camera file: images must have its size, and only pixels that see the floor are used");
  app.add_option("--modes", modes, "colour modes to learn as well (1 = Clarke's single model; as colour.modes)")
      ->check(CLI::Range(1, 4));
  app.add_option("--min-mode-weight", minModeWeight, "drop modes with less than this share of the pixels")
      ->check(CLI::Range(0.0, 0.5));
  app.add_option("--max-images", maxImages, "use at most this many images, evenly spread over the input (100)")
      ->check(CLI::Range(1, 100000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  std::optional<CameraModel> camera;
  if (!cameraFile.empty()) {
    auto cam = readCameraFile(cameraFile);
    if (!cam.camera) return fail("learn-floor", cam.error);
    camera = cam.camera;
  }
  std::string err;
  std::error_code ec;
  if (!std::filesystem::exists(input, ec)) return fail("learn-floor", "input '" + input + "' does not exist");
  std::unique_ptr<FrameSource> src = std::filesystem::is_directory(input, ec) ? openImageFolder(input, err)
                                                                               : openVideoFile(input, err);
  if (!src) return fail("learn-floor", err);

  // Long inputs: every step-th frame, so that at most maxImages are held.
  const long long total = src->frameCount();
  const long long step = total > maxImages ? (total + maxImages - 1) / maxImages : 1;
  std::vector<cv::Mat> images;
  std::string firstName;
  long long index = 0, skipped = 0;
  Progress progress("learn-floor: reading", total);
  for (;;) {
    std::string ferr;
    auto frame = src->next(ferr);
    if (!ferr.empty()) {
      std::fprintf(stderr, "sightline-cli learn-floor: warning: %s\n", ferr.c_str());
      ++skipped;
    }
    if (!frame) {
      if (src->finished()) break;
      continue;  // an unreadable input was skipped (warned above)
    }
    progress.update(++index);
    if ((index - 1) % step != 0 || static_cast<long long>(images.size()) >= maxImages) continue;
    if (frame->image.type() != CV_8UC3) {
      std::fprintf(stderr, "sightline-cli learn-floor: warning: '%s' is not a colour image (skipped)\n",
                   frame->name.c_str());
      ++skipped;
      continue;
    }
    if (!images.empty() && frame->image.size() != images.front().size()) {
      progress.finish();
      return fail("learn-floor", "image '" + frame->name + "' is " + sizeText(frame->image.size()) +
                                     " but the first image ('" + firstName + "') is " +
                                     sizeText(images.front().size()) + ": all floor images must have one size");
    }
    if (images.empty()) firstName = frame->name;
    images.push_back(frame->image.clone());
  }
  progress.finish();
  if (images.empty()) return fail("learn-floor", "no floor image could be read from '" + input + "'");
  const cv::Size size = images.front().size();
  if (camera && (camera->width != size.width || camera->height != size.height))
    return fail("learn-floor", "the images are " + sizeText(size) + " but the camera model is " +
                                   std::to_string(camera->width) + "x" + std::to_string(camera->height));

  // The floor region: the colour detector's own safe region shapes.
  cv::Mat1b region;
  if (regionName != "all" || camera) {
    ParamValues p(&builtinParamTable());
    std::string e = p.set("colour.region", regionName == "trapezoid" ? 1 : 0);
    if (e.empty()) e = p.set("colour.band_fraction", std::min(fraction, 0.6));
    if (!e.empty()) return fail("learn-floor", e);
    cv::Mat1b visible;
    if (camera) {
      const AnalyticGroundModel ground(*camera);
      visible.create(size);
      for (int v = 0; v < size.height; ++v)
        for (int u = 0; u < size.width; ++u) visible(v, u) = ground.seesFloor(u, v) ? 255 : 0;
    }
    if (regionName == "all") {
      region = visible;
    } else {
      region = ColourDetector::safeRegion(size, p, camera ? &static_cast<const cv::Mat&>(visible) : nullptr);
      if (fraction > 0.6) {  // beyond the parameter's range: a taller band drawn here
        region.setTo(0);
        region.rowRange(size.height - static_cast<int>(fraction * size.height), size.height).setTo(255);
        if (camera) cv::bitwise_and(region, visible, region);
      }
    }
    if (cv::countNonZero(region) == 0)
      return fail("learn-floor", "the floor region is empty (does the camera see the floor in this region?)");
  }
  ColourFloorModel model;
  err = model.learnFromImages(images, region, space == "hs" ? ColourFloorModel::Space::HS : ColourFloorModel::Space::RGB,
                              modes, minModeWeight);
  if (!err.empty()) return fail("learn-floor", err);
  err = model.save(out);
  if (!err.empty()) return fail("learn-floor", err);
  std::printf("learned a %s floor model (%s) from %zu images (%lld skipped) into %s\n", space.c_str(),
              sizeText(size).c_str(), images.size(), skipped, out.c_str());
  std::printf("single model (B,G,R or H,S,-): mean %.4f %.4f %.4f, variance %.6f %.6f %.6f\n", model.mean[0], model.mean[1],
              model.mean[2], model.variance[0], model.variance[1], model.variance[2]);
  for (size_t j = 0; j < model.modes.size(); ++j)
    std::printf("mode %zu: weight %.3f, mean %.4f %.4f %.4f, variance %.6f %.6f %.6f\n", j, model.modes[j].weight,
                model.modes[j].mean[0], model.modes[j].mean[1], model.modes[j].mean[2], model.modes[j].variance[0],
                model.modes[j].variance[1], model.modes[j].variance[2]);
  return 0;
}

Register reg({"learn-floor", "learn the floor colour model from floor images for process --floor-model", run});

}  // namespace
}  // namespace sightline::cli
