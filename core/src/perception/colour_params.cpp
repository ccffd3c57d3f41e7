// The colour detector's parameters (Clarke (seed 003) ch. 5 and the
// single-frame robustness of issue 8): names, ranges, defaults and help.
#include "sightline/perception/detectors.hpp"

namespace sightline {
namespace {
// The shadow test (issue 8, colour_shadow.cpp): the floor in shadow or shade is the
// lit floor's colour times one factor of the light, with the floor's texture.
std::vector<ParamSpec> shadowParams(const std::string& g) {
  std::vector<ParamSpec> s;
  s.push_back({"colour.shadow_test", "Shadows are floor", "", ParamType::Bool, 0, 0, 1, 1,
               "RGB: a region the floor model calls obstacle is floor in a shadow or shade when it is the floor's "
               "colour scaled by one factor of the light (between colour.shadow_ratio and 1, the chromaticity "
               "within colour.shadow_chroma), is not much smoother than the floor, has a soft edge toward the lit "
               "floor (colour.shadow_sharpness), and neither rises to the horizon nor joins a surface that does "
               "(an upright face of the floor's colour does; a shadow lying on the floor never does). "
               "Blind to a low obstacle of the floor's colour and texture, darker than the floor; the two-frame "
               "verification (geometry.verify) tells those apart. Off by default until it is cheaper: it "
               "costs 1.7-2.5 ms per 640x480 frame (the carpet's and the grout's darker floor colour are "
               "candidates too), against 0.7 ms for the colour model.",
               g, {}});
  s.push_back({"colour.shadow_chroma", "Shadow chromaticity tolerance", "", ParamType::Double, 0.03, 0.002, 0.2,
               0.002,
               "Largest difference of a component's share of R+G+B (about 0.33 each on grey) between a shadow "
               "pixel and the floor colour, widened by the floor's own spread at the pixel's darkness. A change "
               "of light keeps the shares; another material usually moves them by more than 0.03.",
               g, {}});
  s.push_back({"colour.shadow_blue", "Bluish shade allowance", "", ParamType::Double, 0.0, 0.0, 0.2, 0.005,
               "How much more blue share a shadow may have than the lit floor: shade lit by the sky through a "
               "window while lamps light the floor is bluer, so the blue channel drops less (0.02-0.04). 0 (the "
               "default): indoor shade is mostly the same lamps' light off walls and ceiling, and a tolerance "
               "toward blue lets a grey wall pass for the shade of a brown floor.",
               g, {}});
  s.push_back({"colour.shadow_texture", "Shadow keeps the floor's texture", "of floor's", ParamType::Double, 0.5,
               0.0, 1.0, 0.05,
               "A shadow region's texture (mean local deviation relative to its brightness: a shadow scales both) "
               "must be at least this fraction of the safe region's; a smooth dark object of the floor's hue "
               "(a plastic base, a painted panel) on a textured floor is not a shadow. 0 = no texture check.",
               g, {}});
  s.push_back({"colour.shadow_step", "Surface step", "of brightness", ParamType::Double, 0.08, 0.01, 0.5, 0.01,
               "Neighbouring candidate pixels (half resolution, smoothed) belong to one surface unless their "
               "brightness differs by more than this fraction: a shadow's interior and its penumbra are one "
               "region, a face and the floor shadow beside it two.",
               g, {}});
  s.push_back({"colour.shadow_sharpness", "Sharpest shadow edge", "", ParamType::Double, 0.5, 0.05, 1.0, 0.01,
               "A shadow's edge toward the lit floor is a penumbra (as wide as the light source seen from the "
               "floor: centimetres to decimetres indoors); an object's outline is sharp. Sharpness (half "
               "resolution): the steepest one-pixel step at the edge over the whole step across five pixels, "
               "about 1 (1/2 with a mixed pixel) for a sharp outline, 1/w for a penumbra w pixels wide. A region "
               "whose median edge toward the lit floor is sharper than this, or that has no such edge, is not "
               "a shadow.",
               g, {}});
  return s;
}

// Single-frame robustness (issue 8): a threshold from the floor's own spread,
// the check of the safe region itself, and wall bases from line structure.
std::vector<ParamSpec> robustnessParams(const std::string& g) {
  std::vector<ParamSpec> s;
  s.push_back({"colour.auto_quantile", "Threshold from the safe region", "quantile", ParamType::Double, 0.0, 0.0,
               0.999, 0.005,
               "When above 0: the likeness threshold is at least this quantile of D over the safe region against "
               "its own model (0.99: 1 % of the region's own pixels lie above it), so a textured or unevenly lit "
               "real floor (stains, carpet, a light gradient) stays floor where a plain floor keeps "
               "colour.threshold. 0 = the fixed threshold (Clarke).",
               g, {}});
  s.push_back({"colour.spread_factor", "Threshold from the floor's spread", "x median D", ParamType::Double, 4.8,
               0.0, 20.0, 0.1,
               "When above 0: the likeness threshold is at least this multiple of the median D of the safe region "
               "against its own model, up to colour.spread_max. A floor whose components scatter with sigma "
               "(grain, stains, a real camera's noise) gives D ~ sigma^2 chi^2(3), median 2.37 sigma^2, 99th "
               "percentile 11.3 sigma^2: 4.8 keeps 99 % of such a floor floor. The median ignores what covers up "
               "to half of the region (a wall corner, a chair leg), which a quantile follows. A plain floor "
               "keeps colour.threshold. 0 = the fixed threshold (Clarke).",
               g, {}});
  s.push_back({"colour.spread_max", "Largest spread threshold", "", ParamType::Double, 0.1, 0.0005, 1.5, 0.0005,
               "Upper bound of the threshold from colour.spread_factor: beyond it the floor's spread would also "
               "take in obstacles of a nearby colour (a wall close ahead).",
               g, {}});
  s.push_back({"colour.brightness_weight", "Weight of brightness steps", "", ParamType::Double, 1.0, 0.0, 1.0, 0.05,
               "RGB, single model: D counts a step along the line from black through the floor colour (the same "
               "floor in a shadow, farther from the lamp, at the image's dim edge) this much, a step off it (another "
               "material) fully. 1 = Clarke's RGB distance; 0.25 counts a brightness step half as far.",
               g, {}});
  s.push_back({"colour.threshold_max", "Largest threshold", "", ParamType::Double, 0.12, 0.0005, 1.5, 0.0005,
               "Upper bound of the threshold taken from the safe region (colour.auto_quantile).", g, {}});
  s.push_back({"colour.region_check", "Check the safe region", "", ParamType::Bool, 1, 0, 1, 1,
               "A straight step edge across most of the image near the safe region (the top of a wall or box "
               "that fills it, against what lies beyond) means the region is not floor: it is reported as an "
               "obstacle ahead and not learned; the model is learned from the floor beyond the edge when that "
               "surface ends below the horizon. Grout and tape lines are ridges, not steps.",
               g, {}});
  s.push_back({"colour.region_check_step", "Blocking edge step", "grey levels", ParamType::Double, 20, 4, 120, 1,
               "Smallest brightness difference between the four rows above and the four rows below the edge.", g,
               {}});
  s.push_back({"colour.region_check_coverage", "Blocking edge width", "of image", ParamType::Double, 0.7, 0.3, 1.0,
               0.05, "Fraction of the columns that must lie on the one straight edge.", g, {}});
  s.push_back({"colour.wall_lines", "Wall bases from lines", "", ParamType::Bool, 1, 0, 1, 1,
               "A long straight step edge below the horizon (a wall meeting the floor: the wall gets other light, "
               "Li et al.'s wall lines) makes what lies above it obstacle, even when the wall has the floor's "
               "colour. Grout, tape and carpet lines are ridges and are removed first.",
               g, {}});
  s.push_back({"colour.wall_line_step", "Wall base step", "grey levels", ParamType::Double, 4, 2, 100, 1,
               "Smallest median brightness difference across a wall base.", g, {}});
  s.push_back({"colour.wall_line_length", "Wall base length", "of image width", ParamType::Double, 0.1, 0.05, 1.0,
               0.01, "Shortest straight segment taken for a wall base.", g, {}});
  for (ParamSpec& spec : shadowParams(g)) s.push_back(std::move(spec));
  return s;
}
}  // namespace

std::vector<ParamSpec> ColourDetector::params() {
  const std::string g = "Colour floor model (Clarke ch. 5)";
  std::vector<ParamSpec> s;
  s.push_back({"colour.enabled", "Colour detector", "", ParamType::Bool, 1, 0, 1, 1,
               "Use the floor colour model (seed 003 ch. 5) in the fusion.", g, {}});
  s.push_back({"colour.space", "Colour space", "", ParamType::Choice, 0, 0, 2, 1,
               "RGB; hue-saturation (ignores brightness; Clarke found it blind to grey/black obstacles); or "
               "chroma: chromaticity with a brightness term that tolerates shadows down to colour.shadow_ratio "
               "of the floor's brightness (illumination-tolerant, issue 8; blind to an obstacle of the floor's "
               "chromaticity within that brightness range).",
               g, {"rgb", "hs", "chroma"}});
  s.push_back({"colour.shadow_ratio", "Darkest shadow", "of floor brightness", ParamType::Double, 0.3, 0.05,
               1.0, 0.01,
               "The darkest shadow tolerated, as a fraction of the lit floor's brightness (a cast shadow keeps the "
               "ambient light: about ambient / (ambient + direct)). Chroma space: a pixel of the floor's "
               "chromaticity is floor while its brightness is between this and 1.5 times the floor's; RGB: the "
               "shadow test (colour.shadow_test) takes pixels down to this fraction.",
               g, {}});
  s.push_back({"colour.model", "Model", "", ParamType::Choice, 0, 0, 1, 1,
               "One mean/variance per component, or one per pixel (Clarke's 2-D model, ch. 5.1).", g,
               {"single", "per_pixel"}});
  s.push_back({"colour.region", "Safe region", "", ParamType::Choice, 1, 0, 1, 1,
               "Region assumed to be floor for run-time learning: a band at the bottom of the image or a "
               "trapezoid in front of the robot (Lorigo; Ulrich & Nourbakhsh). The trapezoid leaves out the band's "
               "lower corners, where a wall, a door or furniture beside the robot stands in real rooms.",
               g, {"bottom_band", "trapezoid"}});
  s.push_back({"colour.band_fraction", "Safe region height", "of image", ParamType::Double, 0.15, 0.02, 0.6, 0.01,
               "Height of the safe region as a fraction of the image height.", g, {}});
  s.push_back({"colour.trap_top_width", "Trapezoid top width", "of image", ParamType::Double, 0.4, 0.05, 1.0, 0.01,
               "Width of the trapezoid's top edge as a fraction of the image width.", g, {}});
  s.push_back({"colour.trap_bottom_width", "Trapezoid bottom width", "of image", ParamType::Double, 0.8, 0.05, 1.0,
               0.01, "Width of the trapezoid's bottom edge as a fraction of the image width.", g, {}});
  s.push_back({"colour.threshold", "Likeness threshold D", "", ParamType::Double, 0.03, 0.0005, 1.5, 0.0005,
               "Threshold on D = sum (p-m)^2/(2v^2+1) (eq. 5.1, components in [0,1]); above it a pixel is "
               "not floor. 0.03 is about 0.1 per RGB component.",
               g, {}});
  s.push_back({"colour.ramp", "Soft ramp", "of threshold", ParamType::Double, 0.5, 0.0, 0.95, 0.05,
               "Evidence rises linearly from 0 at D = t(1-r) to 1 at D = t(1+r); 0 = hard threshold.", g, {}});
  s.push_back({"colour.dim_reference", "Dim floor below", "brightness", ParamType::Double, 0.35, 0.0, 1.0, 0.01,
               "RGB: on a floor darker than this (mean of the model's components, 0..1) the thresholds (colour."
               "threshold, spread_max, threshold_max) shrink with the square of brightness / this, so that "
               "colours compare as they would in normal light: dimming scales every colour difference with the "
               "light, and eq. 5.1's fixed threshold then takes a dark magenta box's face for dark grey floor. "
               "The shrink stops at 1/16 (a floor a quarter as bright). 0 = off (Clarke's fixed threshold).",
               g, {}});
  s.push_back({"colour.adapt_rate", "Adaptation rate", "per frame", ParamType::Double, 0.1, 0.0, 1.0, 0.01,
               "How fast the model follows the safe region (1 = relearn every frame, 0 = never change).", g, {}});
  s.push_back({"colour.guard_fraction", "Keep model if region is obstacle", "of region", ParamType::Double, 0.25,
               0.0, 1.0, 0.05,
               "If more than this fraction of the safe region is called obstacle, an obstacle is in it: the old "
               "model is kept (1 = never keep). Clarke's half lets an obstacle the robot approaches blend into "
               "the model while it covers less than half of the region, until the model takes it for floor; a "
               "quarter stops that, and colour.guard_release_deg lets a kept model go after a turn.",
               g, {}});
  s.push_back({"colour.guard_release_deg", "Release the kept model after a turn of", "deg", ParamType::Double,
               360, 0, 720, 5,
               "While the model is kept (colour.guard_fraction) the robot's odometry is followed: an obstacle "
               "that fills the safe region does not stay in it through a turn this large (or a drive of "
               "colour.guard_release_m); a region that still looks like obstacle then means the model is stale "
               "(the light changed, or it took in an obstacle), and it is learned afresh. A full turn: a robot "
               "turning on the spot in a corner, or between a box and a wall, has one of them in its safe "
               "region through half a turn and more, and with 90 it learned the wall as floor and drove into "
               "it. 0 = keep for ever (Clarke); without odometry the model is kept.",
               g, {}});
  s.push_back({"colour.guard_release_m", "Release the kept model after a drive of", "m", ParamType::Double, 0.5,
               0, 10, 0.05, "See colour.guard_release_deg. 0 = no release by distance.", g, {}});
  s.push_back({"colour.confirm_m", "Confirm the model after driving over its region", "m", ParamType::Double, 0.4,
               0, 5, 0.05,
               "The model of a frame whose safe region it called floor is confirmed once the robot has driven this "
               "far on (within 30 degrees of that heading): it drove over the region, so it was floor. A kept "
               "model (colour.guard_fraction) that calls the region obstacle while the confirmed one calls it "
               "floor has drifted (adapting to a dark object's base and shadow a little each frame, until the lit "
               "floor looked like obstacle all round a robot turning on the spot) and the confirmed model comes "
               "back. Single RGB model only. 0 = off (Clarke).",
               g, {}});
  s.push_back({"colour.adapt_floor_only", "Adapt toward floor-like pixels", "", ParamType::Bool, 0, 0, 1, 1,
               "Run-time adaptation blends the model toward the safe-region pixels it calls floor, so an "
               "obstacle covering less than colour.guard_fraction of the region (a box beside the robot as it "
               "turns) is not taken into the floor colour. Off = Clarke: toward the whole region (the default: "
               "on, the model loses the grout and pattern pixels of a tiled floor and calls more of the far "
               "floor obstacle; the guard's release after a turn undoes what a box beside the robot teaches).",
               g, {}});
  s.push_back({"colour.modes", "Colour modes", "", ParamType::Int, 1, 1, 4, 1,
               "Number of floor colours (k-means modes of the safe region, e.g. 2 for tiles and grout); D is "
               "the smallest eq. 5.1 over the modes. 1 = Clarke's single mean/variance. Single model only.",
               g, {}});
  s.push_back({"colour.driven_over_m", "Learn colours driven over after", "m", ParamType::Double, 0.5, 0.0, 5.0,
               0.05,
               "A second floor colour (tile grout, a rug's pattern) that the safe region keeps holding while the "
               "robot drives forward this far is floor: the region lies in the robot's path, so it drove over "
               "it. Up to two such colours join the model (single model, RGB) and are dropped after 20 m of "
               "travel without them. Needs odometry. 0 = off (Clarke: one colour).",
               g, {}});
  s.push_back({"colour.mode_min_weight", "Minimum mode share", "of region", ParamType::Double, 0.05, 0.0, 0.5, 0.01,
               "Modes holding less than this share of the safe region's pixels are dropped (noise, specks).", g,
               {}});
  s.push_back({"colour.shadow_evidence", "Shadow evidence cap (chroma)", "", ParamType::Double, 0.5, 0.0, 1.0, 0.05,
               "Chroma space, single model: a pixel of the floor's chromaticity that is darker (or brighter) than "
               "the RGB model allows gets at most this evidence: a shadow and a floor-coloured obstacle face look "
               "alike, so with 0.5 the fusion's other detectors decide. 0 = chromaticity alone; 1 = RGB alone.",
               g, {}});
  s.push_back({"colour.connected_min_height_m", "Lowest cut of the floor", "m", ParamType::Double, 0.015, 0.0, 0.5,
               0.005,
               "For colour.connected: obstacle runs lower than an object of this height standing at their base "
               "(grout, a cable, a rug's edge) do not cut the floor off; a skirting board or a wall base does.",
               g, {}});
  s.push_back({"colour.robust_learning", "Learn from the floor-like part", "", ParamType::Bool, 0, 0, 1, 1,
               "Learn and adapt the model from the safe-region pixels that look like its majority (the band's "
               "statistics re-estimated from the pixels within the threshold of them, twice), so a wall corner, "
               "a grout line or an obstacle covering part of the region does not shift the model. Off = "
               "Clarke's mean over the whole region.",
               g, {}});
  s.push_back({"colour.connected", "Floor must reach the safe region", "", ParamType::Bool, 1, 0, 1, 1,
               "The floor is one surface that reaches the robot: floor-coloured pixels with no path of floor "
               "pixels to the safe region (a white wall beyond a dark skirting board, a wall framed by door "
               "edges) are obstacle.",
               g, {}});
  for (ParamSpec& spec : robustnessParams(g)) s.push_back(std::move(spec));
  return s;
}

}  // namespace sightline
