#include "sightline/geometry/four_spot_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace sightline {

namespace {
struct SpotFileError {
  std::string msg;
};

int intField(const nlohmann::json& j, const char* key, int lo, int hi) {
  if (!j.contains(key) || !j[key].is_number_integer())
    throw SpotFileError{std::string("field '") + key + "' must be an integer"};
  const long long v = j[key].get<long long>();
  if (v < lo || v > hi)
    throw SpotFileError{std::string("field '") + key + "' must be in " + std::to_string(lo) + ".." + std::to_string(hi)};
  return static_cast<int>(v);
}

double numberField(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number()) throw SpotFileError{std::string("field '") + key + "' must be a number"};
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw SpotFileError{std::string("field '") + key + "' is not finite"};
  return v;
}

const char* const kSpotNames[4] = {"Ls1 (left near)", "Ls2 (left far)", "Ls3 (right near)", "Ls4 (right far)"};
}  // namespace

std::optional<FourSpotCalibration> parseFourSpotCalibration(const std::string& text, std::string& error) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (!j.is_object() || j.value("format", std::string()) != "sightline-four-spot")
      throw SpotFileError{"not a four-spot file (field 'format' must be \"sightline-four-spot\")"};
    if (intField(j, "version", 1, 1000) != 1) throw SpotFileError{"field 'version': only version 1 is understood"};
    FourSpotCalibration c;
    c.width = intField(j, "image_width", 2, 20000);
    c.height = intField(j, "image_height", 2, 20000);
    const double spacing = numberField(j, "spacing_m");
    if (!(spacing > 0.01 && spacing < 5.0)) throw SpotFileError{"field 'spacing_m' must be in 0.01..5 (metres)"};
    c.halfSpacing_m = spacing / 2;
    if (j.contains("rig_y_m")) c.rigY_m = numberField(j, "rig_y_m");
    const auto& s = j.contains("spots_px") ? j["spots_px"] : nlohmann::json();
    if (!s.is_array() || s.size() != 4) throw SpotFileError{"field 'spots_px' must be a list of four [u, v] pixels"};
    for (int i = 0; i < 4; ++i) {
      const auto& p = s[static_cast<size_t>(i)];
      const std::string name = std::string("spot ") + kSpotNames[i];
      if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
        throw SpotFileError{"field 'spots_px': " + name + " must be [u, v]"};
      const double u = p[0].get<double>(), v = p[1].get<double>();
      if (!(u >= -0.5 && v >= -0.5 && u <= c.width - 0.5 && v <= c.height - 0.5))
        throw SpotFileError{"field 'spots_px': " + name + " lies outside the " + std::to_string(c.width) + "x" +
                            std::to_string(c.height) + " image"};
      c.spots.px[i] = {u, v};
    }
    return c;
  } catch (const SpotFileError& e) {
    error = e.msg;
  } catch (const nlohmann::json::exception& e) {
    error = std::string("not valid JSON: ") + e.what();
  }
  return std::nullopt;
}

std::optional<FourSpotCalibration> readFourSpotCalibration(const std::string& path, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot open four-spot file '" + path + "'";
    return std::nullopt;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  auto c = parseFourSpotCalibration(ss.str(), error);
  if (!c) error = path + ": " + error;
  return c;
}

std::string fourSpotCalibrationToJson(const FourSpotCalibration& c) {
  nlohmann::json spots = nlohmann::json::array();
  for (const auto& p : c.spots.px) spots.push_back({p.x(), p.y()});
  const nlohmann::json j{{"format", "sightline-four-spot"}, {"version", 1},
                         {"image_width", c.width},          {"image_height", c.height},
                         {"spacing_m", 2 * c.halfSpacing_m}, {"rig_y_m", c.rigY_m},
                         {"spots_px", spots}};
  return j.dump(2) + "\n";
}

std::string writeFourSpotCalibration(const std::string& path, const FourSpotCalibration& c) {
  return writeFileAtomic(path, fourSpotCalibrationToJson(c));
}

}  // namespace sightline
