// Preset (parameter file, JSON): the text goes through the same steps as
// ParamValues::loadPreset (JSON parse, then fromJson against a table holding
// every parameter type, a renamed and a retired key). A refused preset leaves
// the values as they were; an accepted one leaves every value in range.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "sightline/common/params.hpp"

using namespace sightline;

namespace {
const ParamTable& table() {
  static const ParamTable t = [] {
    ParamTable tb;
    ParamSpec d;
    d.key = "fusion.threshold";
    d.type = ParamType::Double;
    d.def = 0.5;
    d.min = 0;
    d.max = 1;
    ParamSpec i = d;
    i.key = "median.ksize";
    i.type = ParamType::Int;
    i.def = 5;
    i.min = 1;
    i.max = 31;
    ParamSpec b = d;
    b.key = "undistort.enabled";
    b.type = ParamType::Bool;
    b.def = 1;
    b.max = 1;
    ParamSpec c = d;
    c.key = "planner.kind";
    c.type = ParamType::Choice;
    c.choices = {"force", "gap", "wall"};
    c.def = 0;
    c.max = 2;
    tb.add({d, i, b, c});
    tb.addRename("fusion.thresh", "fusion.threshold");
    tb.addRetired("old.unused");
    return tb;
  }();
  return t;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ParamValues v(&table());
  const nlohmann::json before = v.toJson();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception&) {
    return 0;  // loadPreset reports "is not valid JSON"
  }
  const std::string err = v.fromJson(j);
  if (!err.empty()) {
    if (v.toJson() != before) std::abort();  // the old state is kept
    return 0;
  }
  for (const auto& s : table().specs()) {
    const double x = v.get(s.key);
    if (!(x >= s.min && x <= s.max)) std::abort();
  }
  return 0;
}
