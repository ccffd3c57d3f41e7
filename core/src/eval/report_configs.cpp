// The detector configurations the report evaluates, and the methods of the
// ranging experiment, from the detector registry.
#include <cstdio>

#include "sightline/perception/detector_registry.hpp"

#include "report_steps.hpp"
#include "sightline/eval/report.hpp"

namespace sightline {
namespace {

// Parameters read here (checked against the table by a test).
const DoubleParam kFusionThreshold{"fusion.threshold"};


using report_detail::fmt;

// "the defaults" or `k=v, ...` for the values of p that differ from def.
std::string paramDiff(const ParamValues& p, const ParamValues& def) {
  std::string s;
  for (const auto& [k, v] : p.values()) {
    if (def.values().count(k) && def.values().at(k) == v) continue;
    char b[96];
    std::snprintf(b, sizeof b, "%s%s=%g", s.empty() ? "" : ", ", k.c_str(), v);
    s += b;
  }
  return s.empty() ? "the defaults" : "`" + s + "`";
}

std::string enableKey(const std::string& d) {
  const DetectorInfo* info = findDetector(d);
  return info ? info->enableKey() : d + ".enabled";
}
std::string weightKey(const std::string& d) {
  const DetectorInfo* info = findDetector(d);
  return info ? info->weightKey() : "fusion.w_" + d;
}

// The registry's detectors whose enable and weight keys are in the table (a
// detector registered after the table was built is not).
std::vector<std::string> tableDetectors(const ParamTable& table) {
  std::vector<std::string> detectors;
  for (const auto& d : detectorRegistry())
    if (table.find(d.enableKey()) && table.find(d.weightKey())) detectors.push_back(d.name);
  return detectors;
}

}  // namespace

std::vector<DetectorConfig> reportConfigurations(const ParamTable& table) {
  std::vector<DetectorConfig> out;
  const ParamValues def(&table);
  const std::vector<std::string> detectors = tableDetectors(table);
  for (const auto& d : detectors) {
    DetectorConfig c;
    c.name = d;
    c.single = true;
    c.params = def;
    for (const auto& o : detectors) c.params.set(enableKey(o), o == d ? 1 : 0);
    c.params.set(weightKey(d), 1.0);
    if (table.find("fusion.mode")) c.params.set("fusion.mode", 0);
    c.description = d + " alone: " + paramDiff(c.params, def);
    out.push_back(std::move(c));
  }
  DetectorConfig fused;
  fused.name = kFusedDefaultConfig;
  fused.params = def;
  std::string enabled;
  for (const auto& d : detectors)
    if (def.getBool(enableKey(d)))
      enabled += (enabled.empty() ? "" : ", ") + d + " w=" + fmt("%g", def.get(weightKey(d)));
  fused.description = "the default parameters: weighted sum (Clarke eq. 8.1) of " + enabled + ", threshold " +
                      fmt("%g", def.get(kFusionThreshold));
  out.push_back(fused);
  if (table.find("fusion.mode")) {
    DetectorConfig med;
    med.name = kFusedMedianConfig;
    med.params = def;
    med.params.set("fusion.mode", 1);
    med.description = "the default detectors, fused by the column-wise median of their contact rows (Lorigo et al.): " +
                      paramDiff(med.params, def);
    out.push_back(med);
  }
  if (table.find("geometry.verify")) {
    const bool on = def.getBool("geometry.verify");
    DetectorConfig geo;
    geo.name = on ? kFusedAppearanceConfig : kFusedGeometryConfig;
    geo.params = def;
    geo.params.set("geometry.verify", on ? 0 : 1);
    geo.description = std::string(on ? "the default detectors without" : "the default detectors with") +
                      " the geometric verification over two frames (floor homography from odometry, refined; "
                      "needs a moving robot): " + paramDiff(geo.params, def);
    out.push_back(geo);
  }
  return out;
}

std::vector<RangingMethod> rangingMethods(const std::vector<DetectorConfig>& configs, const ParamValues& defaults) {
  // Clarke's two ranged methods (colour, edge; seed 003 sec. 9.1), the default
  // fusion, and the renderer's label as the geometric limit.
  std::vector<RangingMethod> methods;
  for (const auto& c : configs)
    if (c.name == "colour" || c.name == "edge" || c.name == kFusedDefaultConfig) methods.push_back({c.name, c.params});
  methods.push_back({kGroundTruthRangingMethod, defaults, true});
  return methods;
}

}  // namespace sightline
