// The detector configurations the report evaluates, and the methods of the
// ranging experiment: the one place that builds per-detector parameter keys
// for the evaluation (to be switched to the detector registry, issue 7 item 1).
#include <cstdio>

#include "report_steps.hpp"
#include "sightline/eval/report.hpp"

namespace sightline {
namespace {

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

std::string enableKey(const std::string& d) { return d + ".enabled"; }
std::string weightKey(const std::string& d) { return "fusion.w_" + d; }

// Detectors of the table: an "<d>.enabled" key with a matching "fusion.w_<d>" weight.
std::vector<std::string> tableDetectors(const ParamTable& table) {
  std::vector<std::string> detectors;
  const std::string suffix = ".enabled";
  for (const auto& s : table.specs()) {
    if (s.key.size() <= suffix.size() || s.key.compare(s.key.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string d = s.key.substr(0, s.key.size() - suffix.size());
    if (table.find(weightKey(d))) detectors.push_back(d);
  }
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
                      fmt("%g", def.get("fusion.threshold"));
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
