// sightline-cli learn-floor: learn Clarke's floor colour model (seed 003 ch. 5,
// per-pixel and single) from images of floor only, for `process --floor-model`.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>

#include "cli_util.hpp"
#include "command.hpp"
#include "learn_floor_steps.hpp"
#include "sightline/perception/detectors.hpp"

namespace sightline::cli {
namespace {

using namespace learn_floor;

void addOptions(CLI::App& app, Args& a) {
  app.add_option("--input", a.input, "image folder (sorted by name) or video file of floor views")->required();
  app.add_option("--out", a.out, "model file to write (OpenCV FileStorage: .yml, .yaml or .json)")->required();
  app.add_option("--space", a.space, "colour space: rgb or hs")->check(CLI::IsMember({"rgb", "hs"}));
  app.add_option("--region", a.region,
                 "part of each image that is floor: all, bottom_band or trapezoid (as colour.region)")
      ->check(CLI::IsMember({"all", "bottom_band", "trapezoid"}));
  app.add_option("--fraction", a.fraction, "height of the bottom band / trapezoid as a fraction of the image (0.5)")
      ->check(CLI::Range(0.02, 1.0));
  app.add_option("--camera", a.cameraFile,
                 "camera file: images must have its size, and only pixels that see the floor are used");
  app.add_option("--modes", a.modes, "colour modes to learn as well (1 = Clarke's single model; as colour.modes)")
      ->check(CLI::Range(1, 4));
  app.add_option("--min-mode-weight", a.minModeWeight, "drop modes with less than this share of the pixels")
      ->check(CLI::Range(0.0, 0.5));
  app.add_option("--max-images", a.maxImages, "use at most this many images, evenly spread over the input (100)")
      ->check(CLI::Range(1, 100000));
}

void printModel(const ColourFloorModel& m) {
  std::printf("single model (B,G,R or H,S,-): mean %.4f %.4f %.4f, variance %.6f %.6f %.6f\n", m.mean[0], m.mean[1],
              m.mean[2], m.variance[0], m.variance[1], m.variance[2]);
  for (size_t j = 0; j < m.modes.size(); ++j)
    std::printf("mode %zu: weight %.3f, mean %.4f %.4f %.4f, variance %.6f %.6f %.6f\n", j, m.modes[j].weight,
                m.modes[j].mean[0], m.modes[j].mean[1], m.modes[j].mean[2], m.modes[j].variance[0],
                m.modes[j].variance[1], m.modes[j].variance[2]);
}

int run(int argc, char** argv) {
  CLI::App app{"Learn the floor colour model (Clarke ch. 5) from images of floor only; the region option says "
               "which part of every image is floor (Clarke: the lower half)",
               "learn-floor"};
  Args a;
  addOptions(app, a);
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  std::string err;
  std::optional<CameraModel> camera;
  if (!a.cameraFile.empty() && !(camera = loadCamera(a.cameraFile, err))) return fail("learn-floor", err);
  std::error_code ec;
  if (!std::filesystem::exists(a.input, ec)) return fail("learn-floor", "input '" + a.input + "' does not exist");
  std::unique_ptr<FrameSource> src = openInput(a.input, err);
  if (!src) return fail("learn-floor", err);
  std::vector<cv::Mat> images;
  long long skipped = 0;
  if (err = readImages(*src, a.maxImages, images, skipped); !err.empty()) return fail("learn-floor", err);
  if (images.empty()) return fail("learn-floor", "no floor image could be read from '" + a.input + "'");
  const cv::Size size = images.front().size();
  if (camera && (camera->width != size.width || camera->height != size.height))
    return fail("learn-floor", "the images are " + sizeText(size) + " but the camera model is " +
                                   std::to_string(camera->width) + "x" + std::to_string(camera->height));
  cv::Mat1b region;
  if (err = floorRegion(a, size, camera, region); !err.empty()) return fail("learn-floor", err);
  ColourFloorModel model;
  const auto space = a.space == "hs" ? ColourFloorModel::Space::HS : ColourFloorModel::Space::RGB;
  if (err = model.learnFromImages(images, region, space, a.modes, a.minModeWeight); !err.empty())
    return fail("learn-floor", err);
  if (err = model.save(a.out); !err.empty()) return fail("learn-floor", err);
  std::printf("learned a %s floor model (%s) from %zu images (%lld skipped) into %s\n", a.space.c_str(),
              sizeText(size).c_str(), images.size(), skipped, a.out.c_str());
  printModel(model);
  return 0;
}

Register reg({"learn-floor", "learn the floor colour model from floor images for process --floor-model", run});

}  // namespace
}  // namespace sightline::cli
