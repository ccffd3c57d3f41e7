#include "sightline/geometry/ground_lut.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sightline/common/params.hpp"

namespace sightline {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

bool GroundLut::nodeValid(int i, int j) const {
  return i >= 0 && j >= 0 && i < nodeCols && j < nodeRows && !std::isnan(x_m[static_cast<size_t>(j) * nodeCols + i]);
}

std::optional<Eigen::Vector2d> GroundLut::lookup(double u, double v) const {
  if (!(u >= 0 && v >= 0 && u <= imageWidth - 1 && v <= imageHeight - 1)) return std::nullopt;
  const double fu = u / step_px, fv = v / step_px;
  int i = static_cast<int>(fu), j = static_cast<int>(fv);
  if (i >= nodeCols - 1) i = nodeCols - 2;
  if (j >= nodeRows - 1) j = nodeRows - 2;
  const double a = fu - i, b = fv - j;
  double X = 0, Y = 0, W = 0;
  const int di[4] = {0, 1, 0, 1}, dj[4] = {0, 0, 1, 1};
  const double f[4] = {(1 - a) * (1 - b), a * (1 - b), (1 - a) * b, a * b};
  for (int k = 0; k < 4; ++k) {
    const size_t n = static_cast<size_t>(j + dj[k]) * nodeCols + (i + di[k]);
    if (std::isnan(x_m[n])) return std::nullopt;
    X += f[k] * w[n] * x_m[n];
    Y += f[k] * w[n] * y_m[n];
    W += f[k] * w[n];
  }
  if (!(W > 0)) return std::nullopt;
  return Eigen::Vector2d(X / W, Y / W);
}

GroundLut groundLutFromCamera(const CameraModel& cam, int step_px, double maxRange_m) {
  GroundLut t;
  t.imageWidth = cam.width;
  t.imageHeight = cam.height;
  t.step_px = step_px;
  t.nodeCols = GroundLut::nodesFor(cam.width, step_px);
  t.nodeRows = GroundLut::nodesFor(cam.height, step_px);
  t.maxRange_m = maxRange_m;
  t.source = "camera '" + cam.name + "'";
  std::vector<cv::Point2d> px;
  for (int j = 0; j < t.nodeRows; ++j)
    for (int i = 0; i < t.nodeCols; ++i) px.emplace_back(i * step_px, j * step_px);
  const std::vector<cv::Point2d> xn = cam.undistortPixels(px);
  const Eigen::Matrix3d R = cam.robotFromCamera();
  const Eigen::Vector3d c = cam.positionInRobot();
  t.x_m.assign(px.size(), kNaN);
  t.y_m.assign(px.size(), kNaN);
  t.w.assign(px.size(), kNaN);
  for (size_t n = 0; n < px.size(); ++n) {
    // The ray through the node, scaled so that its camera-frame z is 1: then
    // for an undistorted pinhole camera it (and its slope) is linear in the pixel.
    const Eigen::Vector3d ray = R * Eigen::Vector3d(xn[n].x, xn[n].y, 1.0);
    if (ray.z() > -1e-3 * ray.norm()) continue;  // at or above the horizon (as AnalyticGroundModel)
    const double s = -c.z() / ray.z();
    const double x = c.x() + s * ray.x(), y = c.y() + s * ray.y();
    if (maxRange_m > 0 && std::hypot(x, y) > maxRange_m) continue;
    t.x_m[n] = x;
    t.y_m[n] = y;
    t.w[n] = 1.0 / s;  // proportional to -ray.z: linear in the pixel for a pinhole camera
  }
  return t;
}

std::string groundLutToJson(const GroundLut& t) {
  using nlohmann::json;
  const auto arr = [](const std::vector<double>& v, const std::vector<double>& validRef) {
    json a = json::array();
    for (size_t i = 0; i < v.size(); ++i) a.push_back(std::isnan(validRef[i]) ? json(nullptr) : json(v[i]));
    return a;
  };
  json j{{"format", "sightline-ground-lut"},
         {"version", 1},
         {"image_width", t.imageWidth},
         {"image_height", t.imageHeight},
         {"step_px", t.step_px},
         {"node_cols", t.nodeCols},
         {"node_rows", t.nodeRows},
         {"max_range_m", t.maxRange_m},
         {"source", t.source},
         {"x_m", arr(t.x_m, t.x_m)},
         {"y_m", arr(t.y_m, t.x_m)},
         {"w", arr(t.w, t.x_m)}};
  return j.dump() + "\n";
}

namespace {
struct LutError {
  std::string msg;
};

int intField(const nlohmann::json& j, const char* key, int lo, int hi) {
  if (!j.contains(key) || !j[key].is_number_integer()) throw LutError{std::string("field '") + key + "' must be an integer"};
  const long long v = j[key].get<long long>();
  if (v < lo || v > hi)
    throw LutError{std::string("field '") + key + "' must be in " + std::to_string(lo) + ".." + std::to_string(hi)};
  return static_cast<int>(v);
}

std::vector<double> nodeArray(const nlohmann::json& j, const char* key, size_t n) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != n)
    throw LutError{std::string("field '") + key + "' must be a list of " + std::to_string(n) + " numbers or nulls"};
  std::vector<double> out(n, kNaN);
  for (size_t i = 0; i < n; ++i) {
    const auto& e = j[key][i];
    if (e.is_null()) continue;
    if (!e.is_number()) throw LutError{std::string("field '") + key + "[" + std::to_string(i) + "]' is not a number"};
    out[i] = e.get<double>();
    if (!std::isfinite(out[i])) throw LutError{std::string("field '") + key + "[" + std::to_string(i) + "]' is not finite"};
  }
  return out;
}
}  // namespace

std::optional<GroundLut> parseGroundLut(const std::string& text, std::string& error) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (!j.is_object() || j.value("format", std::string()) != "sightline-ground-lut")
      throw LutError{"not a ground lookup table (field 'format' must be \"sightline-ground-lut\")"};
    if (intField(j, "version", 1, 1000) != 1) throw LutError{"field 'version': only version 1 is understood"};
    static const char* const kKnown[] = {"format", "version", "image_width", "image_height", "step_px", "node_cols",
                                         "node_rows", "x_m", "y_m", "w", "max_range_m", "source"};
    for (const auto& [key, value] : j.items())  // a misspelt key must not be silently ignored
      if (std::find(std::begin(kKnown), std::end(kKnown), key) == std::end(kKnown))
        throw LutError{"unknown field '" + key + "'"};
    GroundLut t;
    t.imageWidth = intField(j, "image_width", 2, 20000);
    t.imageHeight = intField(j, "image_height", 2, 20000);
    t.step_px = intField(j, "step_px", 1, 1000);
    t.nodeCols = intField(j, "node_cols", 2, 20001);
    t.nodeRows = intField(j, "node_rows", 2, 20001);
    if (t.nodeCols != GroundLut::nodesFor(t.imageWidth, t.step_px) ||
        t.nodeRows != GroundLut::nodesFor(t.imageHeight, t.step_px))
      throw LutError{"fields 'node_cols'/'node_rows' do not match image size and step_px"};
    const size_t n = static_cast<size_t>(t.nodeCols) * t.nodeRows;
    t.x_m = nodeArray(j, "x_m", n);
    t.y_m = nodeArray(j, "y_m", n);
    t.w = nodeArray(j, "w", n);
    for (size_t i = 0; i < n; ++i) {
      if (std::isnan(t.x_m[i]) != std::isnan(t.y_m[i]) || std::isnan(t.x_m[i]) != std::isnan(t.w[i]))
        throw LutError{"node " + std::to_string(i) + ": x_m, y_m and w must be all numbers or all null"};
      if (!std::isnan(t.w[i]) && !(t.w[i] > 0)) throw LutError{"field 'w[" + std::to_string(i) + "]' must be positive"};
    }
    if (j.contains("max_range_m")) {
      const auto& r = j["max_range_m"];
      if (!r.is_number() || !(r.get<double>() >= 0) || r.get<double>() > 1e6)
        throw LutError{"field 'max_range_m' must be a number of metres, 0 or more"};
      t.maxRange_m = r.get<double>();
    }
    if (j.contains("source")) {
      if (!j["source"].is_string()) throw LutError{"field 'source' must be a string"};
      t.source = j["source"].get<std::string>();
    }
    return t;
  } catch (const LutError& e) {
    error = e.msg;
  } catch (const nlohmann::json::exception& e) {
    error = std::string("not valid JSON: ") + e.what();
  }
  return std::nullopt;
}

std::optional<GroundLut> readGroundLut(const std::string& path, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot open ground lookup table '" + path + "'";
    return std::nullopt;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  auto t = parseGroundLut(ss.str(), error);
  if (!t) error = path + ": " + error;
  return t;
}

std::string writeGroundLut(const std::string& path, const GroundLut& lut) {
  return writeFileAtomic(path, groundLutToJson(lut));
}

}  // namespace sightline
