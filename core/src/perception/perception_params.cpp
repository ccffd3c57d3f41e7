// The perception parameter table: every registered detector's parameters, its
// fusion weight, and the fusion and floor-contact settings.
#include "sightline/perception/detector_registry.hpp"
#include "sightline/perception/segmenter.hpp"
#include "sightline/perception/two_frame/floor_verifier.hpp"

namespace sightline {

std::vector<ParamSpec> perceptionParams() {
  std::vector<ParamSpec> s;
  for (const DetectorInfo& d : detectorRegistry()) {
    const std::vector<ParamSpec> p = d.params();
    s.insert(s.end(), p.begin(), p.end());
  }
  const std::string g = "Fusion (Clarke ch. 8)";
  s.push_back({"fusion.mode", "Fusion", "", ParamType::Choice, 0, 0, 1, 1,
               "Weighted sum of the evidence maps and a threshold (Clarke eq. 8.1), or the column-wise median "
               "of each detector's contact row (Lorigo et al.).",
               g, {"weighted_sum", "column_median"}});
  for (const DetectorInfo& d : detectorRegistry()) s.push_back(d.weightSpec());
  s.push_back({"fusion.normalise", "Normalise weights", "", ParamType::Bool, 1, 0, 1, 1,
               "Divide I by the sum of the enabled detectors' weights, so I stays in [0,1].", g, {}});
  s.push_back({"fusion.threshold", "Obstacle threshold", "", ParamType::Double, 0.5, 0.01, 1.0, 0.01,
               "A pixel with fused intensity I at or above this is obstacle (also each detector's cut-off in "
               "column-median fusion).",
               g, {}});
  s.push_back({"fusion.open_px", "Remove thin structures", "px", ParamType::Int, 1, 1, 31, 1,
               "Morphological opening of the obstacle mask with a square of this side (1 = off); removes "
               "grout lines and specks thinner than it.",
               g, {}});
  s.push_back({"fusion.min_height_m", "Minimum obstacle height", "m", ParamType::Double, 0.01, 0.0, 0.2, 0.001,
               "Obstacles stand up from the floor: a run of obstacle pixels up a column that is shorter than an "
               "object of this height standing at its base would be is flat (tile grout, tape, a shadow's edge) "
               "and is called floor. 0 = off.",
               g, {}});
  s.push_back({"fusion.min_width_m", "Minimum obstacle width", "m", ParamType::Double, 0.015, 0.0, 0.2, 0.001,
               "Obstacles have width: a run of obstacle pixels along an image row narrower than an object of this "
               "width at that row's floor distance (a grout line running toward the horizon) is called floor. "
               "0 = off.",
               g, {}});
  for (auto& p : two_frame::FloorVerifier::params()) s.push_back(p);
  const std::string gc = "Floor contacts";
  s.push_back({"contacts.max_range_m", "Maximum range", "m", ParamType::Double, 3.0, 0.1, 20.0, 0.1,
               "Contacts farther than this are reported as free rays ending at this range.", gc, {}});
  s.push_back({"contacts.min_run_px", "Minimum obstacle run", "px", ParamType::Int, 3, 1, 50, 1,
               "A contact needs this many obstacle pixels in a row up the column (ignores specks).", gc, {}});
  return s;
}

// The segmentation pane's view used to be the core parameter "fusion.view";
// it is a GUI setting now. Presets that still carry it load (it is ignored).
std::vector<std::string> retiredPerceptionKeys() { return {"fusion.view"}; }

}  // namespace sightline
