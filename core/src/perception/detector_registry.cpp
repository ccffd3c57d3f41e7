// The one list of obstacle detectors (see detector_registry.hpp).
#include "sightline/perception/detector_registry.hpp"

#include <algorithm>
#include <stdexcept>

#include "sightline/perception/detectors.hpp"
#include "sightline/perception/features/ipt_detector.hpp"
#include "sightline/perception/two_frame/region_disparity_detector.hpp"
#include "sightline/perception/two_frame/warp_subtract_detector.hpp"

namespace sightline {
namespace {

template <class D>
std::function<std::unique_ptr<Detector>()> factory() {
  return [] { return std::make_unique<D>(); };
}

std::vector<DetectorInfo> builtins() {
  // name, label, seed, params, fusion weight, weight help, needs {previous, odometry, ground, colour model}, factory
  return {
      {"colour", "Colour floor model", "seed 003 (Clarke) ch. 5", ColourDetector::params, 0.6,
       "alpha in I = alpha C + beta E + gamma D (eq. 8.1).", {false, false, true, true}, factory<ColourDetector>()},
      {"edge", "Lowest edge per column", "seed 003 (Clarke) ch. 6", EdgeDetector::params, 0.3,
       "beta in I = alpha C + beta E + gamma D (eq. 8.1).", {false, false, false, false}, factory<EdgeDetector>()},
      {"temporal", "Time derivative", "seed 003 (Clarke) ch. 7", TemporalDetector::params, 0.1,
       "gamma in I = alpha C + beta E + gamma D (eq. 8.1).", {true, false, false, false}, factory<TemporalDetector>()},
      {"histogram", "Reference-area histograms", "Ulrich & Nourbakhsh 2000 (cited by seeds 003, 004)",
       HistogramDetector::params, 0.5, "Weight of the reference-area histogram detector when enabled.",
       {false, false, true, false}, factory<HistogramDetector>()},
      {"li", "Li et al. boxes and wall lines", "seed 001 (Li et al.) §II, §V", LiDetector::params, 0.5,
       "Weight of the Li et al. box detector when enabled.", {false, false, true, false}, factory<LiDetector>()},
      {"warp_subtract", "Warp and subtract (odometry homography)", "seed 002 §3 (inverse perspective baseline)",
       WarpSubtractDetector::params, 0.5, "Weight of the warp-and-subtract evidence when enabled.",
       {false, true, true, false}, factory<WarpSubtractDetector>()},
      {"region_disparity", "Region disparity (odometry homography)", "seed 002 §4-5 (regions E, disparity D)",
       RegionDisparityDetector::params, 0.5, "Weight of the region-disparity evidence when enabled.",
       {false, true, true, false}, factory<RegionDisparityDetector>()},
      {"ipt", "Feature IPT classifier", "seed 004 (Bonin-Font & Ortiz)", features::IptDetector::params, 0.5,
       "Weight of the feature IPT evidence when enabled.", {false, true, true, false}, factory<features::IptDetector>()},
  };
}

struct Registry {
  std::vector<DetectorInfo> list = builtins();
  size_t builtinCount = list.size();
  std::uint64_t generation = 1;
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

ParamSpec DetectorInfo::weightSpec() const {
  const std::string help = weightHelp.empty() ? "Weight of the " + label + " evidence in the fused intensity (eq. 8.1)."
                                              : weightHelp;
  return {weightKey(), "Weight " + label, "", ParamType::Double, defaultWeight, 0, 1, 0.05, help,
          "Fusion (Clarke ch. 8)", {}};
}

const std::vector<DetectorInfo>& detectorRegistry() { return registry().list; }

const DetectorInfo* findDetector(const std::string& name) {
  for (const auto& d : registry().list)
    if (d.name == name) return &d;
  return nullptr;
}

void registerDetector(DetectorInfo info) {
  if (info.name.empty() || info.name.find('.') != std::string::npos)
    throw std::invalid_argument("registerDetector: the name must be non-empty and contain no '.'");
  if (!info.make || !info.params) throw std::invalid_argument("registerDetector: '" + info.name + "' needs make and params");
  if (info.name == "fused") throw std::invalid_argument("registerDetector: 'fused' is reserved");
  if (findDetector(info.name)) throw std::invalid_argument("registerDetector: '" + info.name + "' is already registered");
  registry().list.push_back(std::move(info));
  ++registry().generation;
}

bool unregisterDetector(const std::string& name) {
  Registry& r = registry();
  const auto it = std::find_if(r.list.begin() + static_cast<std::ptrdiff_t>(r.builtinCount), r.list.end(),
                               [&](const DetectorInfo& d) { return d.name == name; });
  if (it == r.list.end()) return false;
  r.list.erase(it);
  ++r.generation;
  return true;
}

std::uint64_t detectorRegistryGeneration() { return registry().generation; }

}  // namespace sightline
