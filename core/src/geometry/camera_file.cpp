// ROS camera_info YAML (as written by camera_calibration) plus a `mount:` map.
#include <cmath>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "sightline/common/params.hpp"
#include "sightline/geometry/camera_model.hpp"

namespace sightline {
namespace {

struct FieldError {
  std::string msg;
};

YAML::Node need(const YAML::Node& n, const std::string& key, const std::string& path) {
  if (!n.IsMap() || !n[key]) throw FieldError{"missing field '" + path + key + "'"};
  return n[key];
}

double num(const YAML::Node& n, const std::string& field) {
  double v = 0;
  try {
    if (!n.IsScalar()) throw FieldError{"field '" + field + "' is not a number"};
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw FieldError{"field '" + field + "' is not a number"};
  }
  // YAML spells them .nan and .inf: a camera with one would project nowhere.
  if (!std::isfinite(v)) throw FieldError{"field '" + field + "' must be a finite number"};
  return v;
}

// A whole number in [lo, hi], checked before the conversion (a double out of
// the int range converts to garbage).
int whole(const YAML::Node& n, const std::string& field, int lo, int hi) {
  const double v = num(n, field);
  if (!(v >= lo && v <= hi) || v != std::floor(v))
    throw FieldError{"field '" + field + "' must be in " + std::to_string(lo) + ".." + std::to_string(hi)};
  return static_cast<int>(v);
}

std::vector<double> matrix(const YAML::Node& root, const std::string& key, int rows, int cols) {
  const YAML::Node m = need(root, key, "");
  const int r = whole(need(m, "rows", key + "."), key + ".rows", 0, 64);
  const int c = whole(need(m, "cols", key + "."), key + ".cols", 0, 64);
  if (rows > 0 && (r != rows || c != cols)) {
    std::ostringstream os;
    os << "field '" << key << "' must be " << rows << "x" << cols << ", got " << r << "x" << c;
    throw FieldError{os.str()};
  }
  const YAML::Node d = need(m, "data", key + ".");
  if (!d.IsSequence() || static_cast<int>(d.size()) != r * c)
    throw FieldError{"field '" + key + ".data' must be a list of " + std::to_string(r * c) + " numbers"};
  std::vector<double> out;
  for (size_t i = 0; i < d.size(); ++i) out.push_back(num(d[i], key + ".data[" + std::to_string(i) + "]"));
  return out;
}

void seqFlow(YAML::Emitter& e, const std::vector<double>& v) {
  e << YAML::Flow << YAML::BeginSeq;
  for (double x : v) e << x;
  e << YAML::EndSeq;
}

void emitMatrix(YAML::Emitter& e, const std::string& key, int rows, int cols, const std::vector<double>& v) {
  e << YAML::Key << key << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "rows" << YAML::Value << rows;
  e << YAML::Key << "cols" << YAML::Value << cols;
  e << YAML::Key << "data" << YAML::Value;
  seqFlow(e, v);
  e << YAML::EndMap;
}

}  // namespace

CameraFileResult parseCameraYaml(const std::string& text) {
  CameraFileResult res;
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) return {std::nullopt, "camera file is not a YAML map"};
    CameraModel cam;
    cam.width = whole(need(root, "image_width", ""), "image_width", 1, 20000);
    cam.height = whole(need(root, "image_height", ""), "image_height", 1, 20000);
    const YAML::Node name = need(root, "camera_name", "");
    if (!name.IsScalar()) return {std::nullopt, "field 'camera_name' is not a string"};
    cam.name = name.as<std::string>();
    const auto k = matrix(root, "camera_matrix", 3, 3);
    cam.fx = k[0];
    cam.cx = k[2];
    cam.fy = k[4];
    cam.cy = k[5];
    if (!(cam.fx > 0) || !(cam.fy > 0)) return {std::nullopt, "field 'camera_matrix' must have positive fx and fy"};
    const YAML::Node model = need(root, "distortion_model", "");
    if (!model.IsScalar()) return {std::nullopt, "field 'distortion_model' is not a string"};
    const std::string dm = model.as<std::string>();
    if (dm != "plumb_bob" && dm != "rational_polynomial")
      return {std::nullopt, "field 'distortion_model': '" + dm + "' is not supported (use plumb_bob)"};
    const auto d = matrix(root, "distortion_coefficients", -1, -1);
    if (d.size() < 5 && !d.empty())
      return {std::nullopt, "field 'distortion_coefficients' must hold 5 numbers for plumb_bob"};
    for (size_t i = 0; i < 5 && i < d.size(); ++i) cam.dist[i] = d[i];
    matrix(root, "rectification_matrix", 3, 3);
    matrix(root, "projection_matrix", 3, 4);
    const YAML::Node m = need(root, "mount", "");
    if (!m.IsMap()) return {std::nullopt, "field 'mount' must be a map"};
    cam.mount.height_m = num(need(m, "height_m", "mount."), "mount.height_m");
    cam.mount.pitch_deg = num(need(m, "pitch_deg", "mount."), "mount.pitch_deg");
    cam.mount.roll_deg = num(need(m, "roll_deg", "mount."), "mount.roll_deg");
    cam.mount.yaw_deg = num(need(m, "yaw_deg", "mount."), "mount.yaw_deg");
    cam.mount.x_m = num(need(m, "x_m", "mount."), "mount.x_m");
    cam.mount.y_m = num(need(m, "y_m", "mount."), "mount.y_m");
    if (!(cam.mount.height_m > 0)) return {std::nullopt, "field 'mount.height_m' must be positive"};
    // The mount map is ours (the rest is ROS camera_info): a misspelt or
    // invented key there would silently be ignored, so it is refused.
    for (const auto& kv : m) {
      const std::string k = kv.first.as<std::string>();
      if (k != "height_m" && k != "pitch_deg" && k != "roll_deg" && k != "yaw_deg" && k != "x_m" && k != "y_m")
        return {std::nullopt, "field 'mount." + k + "' is unknown (height_m, pitch_deg, roll_deg, yaw_deg, x_m, y_m)"};
    }
    res.camera = cam;
  } catch (const FieldError& e) {
    return {std::nullopt, e.msg};
  } catch (const YAML::Exception& e) {
    return {std::nullopt, std::string("camera file is not valid YAML: ") + e.what()};
  }
  return res;
}

CameraFileResult readCameraFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return {std::nullopt, "cannot open camera file '" + path + "'"};
  std::stringstream ss;
  ss << in.rdbuf();
  auto r = parseCameraYaml(ss.str());
  if (!r.camera) r.error = path + ": " + r.error;
  return r;
}

std::string cameraToYaml(const CameraModel& c) {
  YAML::Emitter e;
  e.SetDoublePrecision(10);
  e << YAML::BeginMap;
  e << YAML::Key << "image_width" << YAML::Value << c.width;
  e << YAML::Key << "image_height" << YAML::Value << c.height;
  e << YAML::Key << "camera_name" << YAML::Value << c.name;
  emitMatrix(e, "camera_matrix", 3, 3, {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1});
  e << YAML::Key << "distortion_model" << YAML::Value << "plumb_bob";
  emitMatrix(e, "distortion_coefficients", 1, 5, {c.dist.begin(), c.dist.end()});
  emitMatrix(e, "rectification_matrix", 3, 3, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  emitMatrix(e, "projection_matrix", 3, 4, {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0});
  e << YAML::Key << "mount" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "height_m" << YAML::Value << c.mount.height_m;
  e << YAML::Key << "pitch_deg" << YAML::Value << c.mount.pitch_deg;
  e << YAML::Key << "roll_deg" << YAML::Value << c.mount.roll_deg;
  e << YAML::Key << "yaw_deg" << YAML::Value << c.mount.yaw_deg;
  e << YAML::Key << "x_m" << YAML::Value << c.mount.x_m;
  e << YAML::Key << "y_m" << YAML::Value << c.mount.y_m;
  e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

std::string writeCameraFile(const std::string& path, const CameraModel& cam) {
  return writeFileAtomic(path, cameraToYaml(cam));
}

}  // namespace sightline
