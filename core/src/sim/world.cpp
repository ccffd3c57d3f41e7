#include "sightline/sim/world.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sightline/sim/sim_robot.hpp"

namespace sightline::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;
using json = nlohmann::json;

// Colours are written RGB in scenario code and files; the renderer uses BGR.
cv::Vec3f rgb(double r, double g, double b) {
  return {static_cast<float>(b), static_cast<float>(g), static_cast<float>(r)};
}

void addRoom(World& w, double x0, double y0, double x1, double y1, double h, cv::Vec3f c) {
  w.walls.push_back({{x0, y0}, {x1, y0}, h, c});
  w.walls.push_back({{x1, y0}, {x1, y1}, h, c});
  w.walls.push_back({{x1, y1}, {x0, y1}, h, c});
  w.walls.push_back({{x0, y1}, {x0, y0}, h, c});
}

Box box(double x, double y, double sx, double sy, double sz, double yaw_deg, cv::Vec3f c) {
  Box b;
  b.centre = {x, y};
  b.sx_m = sx;
  b.sy_m = sy;
  b.sz_m = sz;
  b.yaw_rad = yaw_deg * kDeg;
  b.colour = c;
  return b;
}
Cylinder cyl(double x, double y, double r, double h, cv::Vec3f c) { return {{x, y}, r, h, c}; }
Ball ball(double x, double y, double r, cv::Vec3f c) { return {{x, y}, r, c}; }

// Four legs of a table or chair centred at (x, y).
void addLegs(World& w, double x, double y, double sx, double sy, double r, double h, cv::Vec3f c) {
  for (double dx : {-0.5 * sx, 0.5 * sx})
    for (double dy : {-0.5 * sy, 0.5 * sy}) w.cylinders.push_back(cyl(x + dx, y + dy, r, h, c));
}

Scenario base(const std::string& name, const std::string& description) {
  Scenario s;
  s.name = name;
  s.description = description;
  s.camera = defaultSimCamera();
  return s;
}

Scenario corridor() {
  Scenario s = base("corridor", "Tiled corridor 1.8 m wide with boxes, bins and a ball (the default).");
  World& w = s.world;
  w.floor = {FloorTexture::Tiles, rgb(0.74, 0.72, 0.68), rgb(0.42, 0.40, 0.38), 0.30};
  const cv::Vec3f wall = rgb(0.84, 0.83, 0.77);
  w.walls.push_back({{-1.0, 0.9}, {9.0, 0.9}, 1.0, wall});
  w.walls.push_back({{9.0, -0.9}, {-1.0, -0.9}, 1.0, wall});
  w.walls.push_back({{9.0, 0.9}, {9.0, -0.9}, 1.0, rgb(0.70, 0.76, 0.80)});
  w.walls.push_back({{-1.0, -0.9}, {-1.0, 0.9}, 1.0, wall});
  w.boxes.push_back(box(1.7, 0.40, 0.30, 0.25, 0.25, 20, rgb(0.62, 0.45, 0.28)));
  w.boxes.push_back(box(3.3, -0.45, 0.40, 0.30, 0.35, -10, rgb(0.20, 0.35, 0.70)));
  w.cylinders.push_back(cyl(2.5, 0.55, 0.12, 0.45, rgb(0.75, 0.15, 0.12)));
  w.cylinders.push_back(cyl(4.6, 0.15, 0.08, 0.60, rgb(0.50, 0.50, 0.52)));
  w.balls.push_back(ball(1.2, -0.45, 0.06, rgb(0.85, 0.80, 0.10)));
  return s;
}

Scenario office() {
  Scenario s = base("office", "Carpeted office: a table and a chair on thin black legs, cabinets, boxes.");
  World& w = s.world;
  w.floor = {FloorTexture::Carpet, rgb(0.36, 0.39, 0.46), rgb(0.24, 0.26, 0.32), 0.08};
  addRoom(w, -1.0, -2.5, 5.0, 2.5, 1.0, rgb(0.88, 0.87, 0.82));
  const cv::Vec3f black = rgb(0.05, 0.05, 0.05);
  addLegs(w, 1.8, 0.25, 1.1, 0.7, 0.02, 0.72, black);   // table
  addLegs(w, 1.0, -0.75, 0.4, 0.4, 0.012, 0.45, black); // chair
  w.boxes.push_back(box(3.5, -1.2, 0.5, 0.6, 0.7, 0, rgb(0.55, 0.56, 0.58)));  // filing cabinet
  w.boxes.push_back(box(2.8, 1.5, 0.4, 0.4, 0.3, 15, rgb(0.62, 0.45, 0.28)));
  w.boxes.push_back(box(4.3, 0.6, 0.35, 0.6, 0.45, -5, rgb(0.75, 0.72, 0.60)));
  w.cylinders.push_back(cyl(0.9, 1.3, 0.13, 0.35, rgb(0.25, 0.45, 0.30)));  // bin
  return s;
}

Scenario arena() {
  Scenario s = base("arena", "Plain-floored 4 x 4 m arena with scattered obstacles of various colours.");
  World& w = s.world;
  w.floor = {FloorTexture::Plain, rgb(0.62, 0.62, 0.60), rgb(0.55, 0.55, 0.53), 0.5};
  addRoom(w, -2.0, -2.0, 2.0, 2.0, 0.3, rgb(0.80, 0.70, 0.55));
  w.boxes.push_back(box(0.6, 0.55, 0.25, 0.25, 0.20, 25, rgb(0.85, 0.15, 0.12)));
  w.boxes.push_back(box(-0.5, 1.1, 0.30, 0.20, 0.25, 30, rgb(0.15, 0.30, 0.85)));
  w.boxes.push_back(box(0.4, -1.2, 0.20, 0.35, 0.15, -20, rgb(0.90, 0.80, 0.10)));
  w.cylinders.push_back(cyl(0.9, -0.35, 0.10, 0.30, rgb(0.15, 0.65, 0.20)));
  w.cylinders.push_back(cyl(-0.9, -0.9, 0.08, 0.40, rgb(0.55, 0.20, 0.65)));
  w.cylinders.push_back(cyl(1.4, 1.3, 0.12, 0.25, rgb(0.92, 0.92, 0.92)));
  w.balls.push_back(ball(0.2, 0.05, 0.06, rgb(1.00, 0.50, 0.05)));
  w.balls.push_back(ball(-0.2, -0.6, 0.08, rgb(0.10, 0.75, 0.80)));
  s.start = {-1.4, 0.0, 0.0};
  return s;
}

Scenario shadows() {
  Scenario s = base("shadows", "Low, strong light: tall obstacles cast long dark shadows across the floor.");
  World& w = s.world;
  w.floor = {FloorTexture::Plain, rgb(0.72, 0.70, 0.66), rgb(0.66, 0.64, 0.60), 0.5};
  addRoom(w, -1.0, -2.0, 5.0, 2.0, 0.8, rgb(0.85, 0.85, 0.82));
  w.boxes.push_back(box(1.3, -0.6, 0.25, 0.25, 0.60, 10, rgb(0.30, 0.50, 0.75)));
  w.boxes.push_back(box(1.9, 0.7, 0.30, 0.30, 0.45, -15, rgb(0.70, 0.55, 0.35)));
  w.cylinders.push_back(cyl(2.3, -0.3, 0.08, 0.80, rgb(0.60, 0.20, 0.20)));
  w.light.direction = {-0.65, 0.45, -0.55};  // from the far right: shadows fall toward the robot
  w.light.ambient = 0.22;
  w.light.diffuse = 0.90;
  w.light.softness_m = 0.015;
  return s;
}

Scenario camouflage() {
  Scenario s = base("camouflage", "Obstacles coloured like the floor (and one that is not, for reference).");
  World& w = s.world;
  const cv::Vec3f floorColour = rgb(0.56, 0.50, 0.42);
  w.floor = {FloorTexture::Plain, floorColour, rgb(0.52, 0.47, 0.40), 0.5};
  addRoom(w, -1.0, -2.0, 5.0, 2.0, 0.8, rgb(0.80, 0.80, 0.78));
  w.boxes.push_back(box(1.0, 0.1, 0.35, 0.35, 0.25, 10, floorColour));
  w.cylinders.push_back(cyl(1.8, -0.45, 0.12, 0.40, floorColour));
  w.boxes.push_back(box(2.4, 0.6, 0.30, 0.30, 0.30, -20, rgb(0.20, 0.40, 0.70)));
  return s;
}

Scenario carpet() {
  Scenario s = base("carpet", "Strongly patterned carpet (diamond lattice and dots) with a few obstacles.");
  World& w = s.world;
  w.floor = {FloorTexture::Pattern, rgb(0.55, 0.20, 0.18), rgb(0.85, 0.72, 0.42), 0.25};
  addRoom(w, -1.0, -2.0, 5.0, 2.0, 0.8, rgb(0.86, 0.84, 0.78));
  w.boxes.push_back(box(1.3, 0.35, 0.30, 0.30, 0.30, 15, rgb(0.25, 0.35, 0.60)));
  w.cylinders.push_back(cyl(1.9, -0.35, 0.10, 0.45, rgb(0.30, 0.30, 0.32)));
  return s;
}

Scenario tableLegs() {
  Scenario s = base("table-legs", "Thin black table and chair legs on a light floor.");
  World& w = s.world;
  w.floor = {FloorTexture::Plain, rgb(0.76, 0.72, 0.64), rgb(0.70, 0.66, 0.58), 0.5};
  addRoom(w, -1.0, -2.0, 5.0, 2.0, 0.9, rgb(0.86, 0.86, 0.84));
  const cv::Vec3f black = rgb(0.04, 0.04, 0.04);
  addLegs(w, 1.4, 0.0, 0.9, 0.7, 0.018, 0.72, black);
  addLegs(w, 0.8, 0.75, 0.38, 0.38, 0.010, 0.45, black);
  addLegs(w, 2.6, -0.6, 0.38, 0.38, 0.010, 0.45, black);
  return s;
}

Scenario cable() {
  Scenario s = base("cable", "A thin low cable (1 cm high) lying across the robot's path.");
  World& w = s.world;
  w.floor = {FloorTexture::Plain, rgb(0.62, 0.60, 0.56), rgb(0.58, 0.56, 0.52), 0.5};
  addRoom(w, -1.0, -2.0, 5.0, 2.0, 0.8, rgb(0.86, 0.86, 0.84));
  w.boxes.push_back(box(0.85, 0.0, 0.012, 1.6, 0.010, 10, rgb(0.08, 0.08, 0.08)));
  w.boxes.push_back(box(2.6, 0.3, 0.30, 0.30, 0.30, 0, rgb(0.70, 0.30, 0.20)));
  return s;
}

Scenario wallClose() {
  Scenario s = base("wall-close",
                    "A low wall 13 cm in front of the camera fills the bottom of the image (the safe region).");
  World& w = s.world;
  w.floor = {FloorTexture::Tiles, rgb(0.74, 0.72, 0.68), rgb(0.42, 0.40, 0.38), 0.30};
  addRoom(w, -1.0, -2.0, 5.0, 2.0, 0.8, rgb(0.86, 0.84, 0.78));
  w.walls.push_back({{0.21, 1.2}, {0.21, -1.2}, 0.12, rgb(0.70, 0.66, 0.60)});
  return s;
}

Scenario dim() {
  Scenario s = corridor();
  s.name = "dim";
  s.description = "The corridor in dim light (brightness 0.35) with more sensor noise.";
  s.world.light.brightness = 0.35;
  s.world.noiseSigma = 3.0;
  return s;
}

double requireFinite(const json& v, const std::string& where) {
  if (!v.is_number()) throw std::runtime_error(where + " must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw std::runtime_error(where + " must be finite");
  return d;
}

std::string join(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

// Reads one JSON object, remembering which keys were used so that unknown
// (misspelt) keys are refused with their name.
class ObjectReader {
 public:
  ObjectReader(const json& o, std::string where) : o_(o), where_(std::move(where)) {
    if (!o_.is_object()) throw std::runtime_error((where_.empty() ? "scenario" : where_) + " must be an object");
  }
  ~ObjectReader() = default;
  bool has(const std::string& key) const { return o_.contains(key); }
  const json* get(const std::string& key) {
    used_.push_back(key);
    auto it = o_.find(key);
    return it == o_.end() ? nullptr : &*it;
  }
  std::string path(const std::string& key) const { return join(where_, key); }
  double num(const std::string& key, double def) {
    const json* v = get(key);
    return v ? requireFinite(*v, path(key)) : def;
  }
  double positive(const std::string& key, double def) {
    const double d = num(key, def);
    if (!(d > 0)) throw std::runtime_error(path(key) + " must be positive");
    return d;
  }
  double nonNegative(const std::string& key, double def) {
    const double d = num(key, def);
    if (d < 0) throw std::runtime_error(path(key) + " must not be negative");
    return d;
  }
  double range(const std::string& key, double def, double lo, double hi) {
    const double d = num(key, def);
    if (d < lo || d > hi) {
      std::ostringstream m;
      m << path(key) << " must be in " << lo << ".." << hi;
      throw std::runtime_error(m.str());
    }
    return d;
  }
  int integer(const std::string& key, int def, int lo, int hi) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_number_integer() || v->get<long long>() < lo || v->get<long long>() > hi) {
      std::ostringstream m;
      m << path(key) << " must be an integer in " << lo << ".." << hi;
      throw std::runtime_error(m.str());
    }
    return static_cast<int>(v->get<long long>());
  }
  bool boolean(const std::string& key, bool def) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_boolean()) throw std::runtime_error(path(key) + " must be true or false");
    return v->get<bool>();
  }
  std::string string(const std::string& key, const std::string& def) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_string()) throw std::runtime_error(path(key) + " must be a string");
    return v->get<std::string>();
  }
  std::vector<double> numbers(const std::string& key, size_t n, bool required) {
    const json* v = get(key);
    if (!v) {
      if (required) throw std::runtime_error(path(key) + " is missing");
      return {};
    }
    if (!v->is_array() || v->size() != n)
      throw std::runtime_error(path(key) + " must be an array of " + std::to_string(n) + " numbers");
    std::vector<double> out;
    for (size_t i = 0; i < n; ++i) out.push_back(requireFinite((*v)[i], path(key) + "[" + std::to_string(i) + "]"));
    return out;
  }
  Eigen::Vector2d point(const std::string& key) {
    const auto p = numbers(key, 2, true);
    return {p[0], p[1]};
  }
  cv::Vec3f colour(const std::string& key, const cv::Vec3f& def) {
    const auto c = numbers(key, 3, false);
    if (c.empty()) return def;
    for (double x : c)
      if (x < 0 || x > 1) throw std::runtime_error(path(key) + " must be [r, g, b] with values in 0..1");
    return rgb(c[0], c[1], c[2]);
  }
  // Call after reading: refuses keys that were not asked for.
  void finish() const {
    for (auto it = o_.begin(); it != o_.end(); ++it) {
      bool known = false;
      for (const auto& k : used_) known = known || k == it.key();
      if (!known) throw std::runtime_error("unknown field " + path(it.key()));
    }
  }

 private:
  const json& o_;
  std::string where_;
  std::vector<std::string> used_;
};

template <typename F>
void forEachIn(ObjectReader& r, const std::string& key, F&& f) {
  const json* arr = r.get(key);
  if (!arr) return;
  if (!arr->is_array()) throw std::runtime_error(key + " must be an array");
  for (size_t i = 0; i < arr->size(); ++i) {
    ObjectReader item((*arr)[i], key + "[" + std::to_string(i) + "]");
    f(item);
    item.finish();
  }
}

std::optional<FloorTexture> textureFromName(const std::string& n) {
  for (FloorTexture t : {FloorTexture::Plain, FloorTexture::Tiles, FloorTexture::Carpet, FloorTexture::Checker,
                         FloorTexture::Pattern})
    if (n == floorTextureName(t)) return t;
  return std::nullopt;
}

Scenario parseScenario(const json& root) {
  Scenario s;
  s.camera = defaultSimCamera();
  ObjectReader r(root, "");
  s.name = r.string("name", "unnamed");
  s.description = r.string("description", "");
  World& w = s.world;
  if (const json* f = r.get("floor")) {
    ObjectReader fr(*f, "floor");
    const std::string tex = fr.string("texture", floorTextureName(w.floor.texture));
    const auto t = textureFromName(tex);
    if (!t) throw std::runtime_error("floor.texture must be one of plain, tiles, carpet, checker, pattern");
    w.floor.texture = *t;
    w.floor.colour = fr.colour("colour", w.floor.colour);
    w.floor.colour2 = fr.colour("colour2", w.floor.colour2);
    w.floor.scale_m = fr.positive("scale_m", w.floor.scale_m);
    fr.finish();
  }
  forEachIn(r, "walls", [&](ObjectReader& o) {
    Wall x;
    x.a = o.point("a");
    x.b = o.point("b");
    if ((x.a - x.b).norm() < 1e-6) throw std::runtime_error(o.path("b") + " must differ from a");
    x.height_m = o.positive("height_m", x.height_m);
    x.colour = o.colour("colour", x.colour);
    w.walls.push_back(x);
  });
  forEachIn(r, "boxes", [&](ObjectReader& o) {
    Box x;
    x.centre = o.point("centre");
    x.sx_m = o.positive("sx_m", x.sx_m);
    x.sy_m = o.positive("sy_m", x.sy_m);
    x.sz_m = o.positive("sz_m", x.sz_m);
    x.yaw_rad = o.num("yaw_deg", 0.0) * kDeg;
    x.colour = o.colour("colour", x.colour);
    w.boxes.push_back(x);
  });
  forEachIn(r, "cylinders", [&](ObjectReader& o) {
    Cylinder x;
    x.centre = o.point("centre");
    x.radius_m = o.positive("radius_m", x.radius_m);
    x.height_m = o.positive("height_m", x.height_m);
    x.colour = o.colour("colour", x.colour);
    w.cylinders.push_back(x);
  });
  forEachIn(r, "balls", [&](ObjectReader& o) {
    Ball x;
    x.centre = o.point("centre");
    x.radius_m = o.positive("radius_m", x.radius_m);
    x.colour = o.colour("colour", x.colour);
    w.balls.push_back(x);
  });
  if (const json* l = r.get("light")) {
    ObjectReader lr(*l, "light");
    const auto d = lr.numbers("direction", 3, false);
    if (!d.empty()) {
      if (!(d[2] < 0)) throw std::runtime_error("light.direction must point downward (z < 0)");
      w.light.direction = {d[0], d[1], d[2]};
    }
    w.light.ambient = lr.range("ambient", w.light.ambient, 0, 2);
    w.light.diffuse = lr.range("diffuse", w.light.diffuse, 0, 2);
    w.light.brightness = lr.range("brightness", w.light.brightness, 0, 4);
    w.light.shadows = lr.boolean("shadows", w.light.shadows);
    w.light.softness_m = lr.range("softness_m", w.light.softness_m, 0, 1);
    lr.finish();
  }
  w.noiseSigma = r.range("noise_sigma", w.noiseSigma, 0, 64);
  if (const json* c = r.get("camera")) {
    ObjectReader cr(*c, "camera");
    CameraModel& cam = s.camera;
    cam.name = cr.string("name", cam.name);
    const int width = cr.integer("width", cam.width, 8, 8192);
    const int height = cr.integer("height", cam.height, 8, 8192);
    if (cr.has("hfov_deg") || width != cam.width || height != cam.height) {
      const double hfov = cr.range("hfov_deg", 70.0, 1, 170);
      const CameraModel fov = CameraModel::withFov(width, height, hfov);
      cam.width = width;
      cam.height = height;
      cam.fx = fov.fx;
      cam.fy = fov.fy;
      cam.cx = fov.cx;
      cam.cy = fov.cy;
    }
    cam.fx = cr.positive("fx", cam.fx);
    cam.fy = cr.positive("fy", cam.fy);
    cam.cx = cr.num("cx", cam.cx);
    cam.cy = cr.num("cy", cam.cy);
    const auto d = cr.numbers("dist", 5, false);
    if (!d.empty())
      for (int i = 0; i < 5; ++i) cam.dist[i] = d[i];
    if (const json* m = cr.get("mount")) {
      ObjectReader mr(*m, "camera.mount");
      cam.mount.height_m = mr.positive("height_m", cam.mount.height_m);
      cam.mount.pitch_deg = mr.range("pitch_deg", cam.mount.pitch_deg, -90, 90);
      cam.mount.roll_deg = mr.range("roll_deg", cam.mount.roll_deg, -180, 180);
      cam.mount.yaw_deg = mr.range("yaw_deg", cam.mount.yaw_deg, -180, 180);
      cam.mount.x_m = mr.num("x_m", cam.mount.x_m);
      cam.mount.y_m = mr.num("y_m", cam.mount.y_m);
      mr.finish();
    }
    cr.finish();
  }
  if (const json* rb = r.get("robot")) {
    ObjectReader rr(*rb, "robot");
    RobotSpec& sp = s.robot;
    sp.radius_m = rr.positive("radius_m", sp.radius_m);
    sp.maxV_mps = rr.positive("max_v_mps", sp.maxV_mps);
    sp.maxW_radps = rr.positive("max_w_radps", sp.maxW_radps);
    sp.maxAcc_mps2 = rr.positive("max_acc_mps2", sp.maxAcc_mps2);
    sp.maxWAcc_radps2 = rr.positive("max_wacc_radps2", sp.maxWAcc_radps2);
    sp.odomNoiseV = rr.range("odom_noise_v", sp.odomNoiseV, 0, 1);
    sp.odomNoiseW = rr.range("odom_noise_w", sp.odomNoiseW, 0, 1);
    rr.finish();
  }
  if (const json* st = r.get("start")) {
    ObjectReader sr(*st, "start");
    s.start.x_m = sr.num("x_m", 0);
    s.start.y_m = sr.num("y_m", 0);
    s.start.theta_rad = wrapAngle(sr.num("theta_deg", 0) * kDeg);
    sr.finish();
  }
  r.finish();
  return s;
}

json colourJson(const cv::Vec3f& bgr) {
  auto round4 = [](float v) { return std::round(static_cast<double>(v) * 1e4) / 1e4; };
  return json::array({round4(bgr[2]), round4(bgr[1]), round4(bgr[0])});
}
json pointJson(const Eigen::Vector2d& p) { return json::array({p.x(), p.y()}); }

}  // namespace

const char* floorTextureName(FloorTexture t) {
  switch (t) {
    case FloorTexture::Plain: return "plain";
    case FloorTexture::Tiles: return "tiles";
    case FloorTexture::Carpet: return "carpet";
    case FloorTexture::Checker: return "checker";
    case FloorTexture::Pattern: return "pattern";
  }
  return "plain";
}

CameraModel defaultSimCamera() {
  Mount m;
  m.height_m = 0.20;
  m.pitch_deg = 22.0;
  m.x_m = 0.08;
  CameraModel c = CameraModel::withFov(640, 480, 70.0, m);
  c.name = "sightline_sim";
  c.dist = {-0.05, 0.0, 0.0, 0.0, 0.0};
  return c;
}

Scenario rangingScenario(double distance_m) {
  Scenario s;
  s.name = "ranging";
  std::ostringstream d;
  d << "Clarke's ranging experiment (seed 003 sec. 9.1): five orange balls at -60..60 deg, " << distance_m * 1000
    << " mm from the camera, on carpet.";
  s.description = d.str();
  // i-Rat-like: a small robot with a low wide-angle camera at its front, so the
  // balls at +-60 deg and down to 100 mm are in view.
  Mount m;
  m.height_m = 0.08;
  m.pitch_deg = 25.0;
  m.x_m = 0.05;
  s.camera = CameraModel::withFov(640, 480, 130.0, m);
  s.camera.name = "sightline_sim_wide";
  s.camera.dist = {-0.02, 0.0, 0.0, 0.0, 0.0};
  s.robot.radius_m = 0.06;
  s.robot.maxV_mps = 0.3;
  World& w = s.world;
  w.floor = {FloorTexture::Carpet, rgb(0.44, 0.44, 0.47), rgb(0.34, 0.34, 0.37), 0.05};
  w.light.direction = {0.15, 0.1, -1.0};
  const cv::Vec3f orange = rgb(1.0, 0.45, 0.05);
  for (double b : {-60.0, -30.0, 0.0, 30.0, 60.0})
    w.balls.push_back(ball(m.x_m + distance_m * std::cos(b * kDeg), m.y_m + distance_m * std::sin(b * kDeg), 0.02,
                           orange));
  addRoom(w, -2.0, -2.5, 3.0, 2.5, 0.6, rgb(0.86, 0.85, 0.80));
  return s;
}

std::vector<std::string> builtinScenarioNames() {
  return {"corridor", "office", "arena", "shadows", "camouflage", "carpet", "table-legs", "cable", "wall-close",
          "dim", "ranging"};
}

std::optional<Scenario> builtinScenario(const std::string& name) {
  if (name == "corridor") return corridor();
  if (name == "office") return office();
  if (name == "arena") return arena();
  if (name == "shadows") return shadows();
  if (name == "camouflage") return camouflage();
  if (name == "carpet") return carpet();
  if (name == "table-legs") return tableLegs();
  if (name == "cable") return cable();
  if (name == "wall-close") return wallClose();
  if (name == "dim") return dim();
  if (name == "ranging") return rangingScenario(0.30);
  return std::nullopt;
}

std::optional<Scenario> parseScenarioJson(const std::string& text, std::string& error) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    error = std::string("not valid JSON: ") + e.what();
    return std::nullopt;
  }
  try {
    Scenario s = parseScenario(root);
    if (discCollides(s.world, s.start.x_m, s.start.y_m, s.robot.radius_m)) {
      error = "start: the robot's footprint overlaps an obstacle";
      return std::nullopt;
    }
    error.clear();
    return s;
  } catch (const std::exception& e) {
    error = e.what();
    return std::nullopt;
  }
}

std::optional<Scenario> loadScenario(const std::string& nameOrPath, std::string& error) {
  if (auto s = builtinScenario(nameOrPath)) {
    error.clear();
    return s;
  }
  const std::string rangingPrefix = "ranging:";
  if (nameOrPath.rfind(rangingPrefix, 0) == 0) {
    const std::string arg = nameOrPath.substr(rangingPrefix.size());
    char* end = nullptr;
    const double d = std::strtod(arg.c_str(), &end);
    if (arg.empty() || *end != '\0' || !(d >= 0.05 && d <= 3.0)) {
      error = "ranging:<distance_m> needs a distance in metres between 0.05 and 3, got '" + arg + "'";
      return std::nullopt;
    }
    error.clear();
    return rangingScenario(d);
  }
  std::ifstream in(nameOrPath);
  if (!in) {
    std::string names;
    for (const auto& n : builtinScenarioNames()) names += (names.empty() ? "" : ", ") + n;
    error = "'" + nameOrPath + "' is neither a built-in scenario (" + names + ") nor a readable file";
    return std::nullopt;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  auto s = parseScenarioJson(ss.str(), error);
  if (!s) error = nameOrPath + ": " + error;
  return s;
}

std::string scenarioToJson(const Scenario& s) {
  const World& w = s.world;
  json j;
  j["name"] = s.name;
  j["description"] = s.description;
  j["floor"] = {{"texture", floorTextureName(w.floor.texture)},
                {"colour", colourJson(w.floor.colour)},
                {"colour2", colourJson(w.floor.colour2)},
                {"scale_m", w.floor.scale_m}};
  j["walls"] = json::array();
  for (const auto& x : w.walls)
    j["walls"].push_back(
        {{"a", pointJson(x.a)}, {"b", pointJson(x.b)}, {"height_m", x.height_m}, {"colour", colourJson(x.colour)}});
  j["boxes"] = json::array();
  for (const auto& x : w.boxes)
    j["boxes"].push_back({{"centre", pointJson(x.centre)},
                          {"sx_m", x.sx_m},
                          {"sy_m", x.sy_m},
                          {"sz_m", x.sz_m},
                          {"yaw_deg", x.yaw_rad / kDeg},
                          {"colour", colourJson(x.colour)}});
  j["cylinders"] = json::array();
  for (const auto& x : w.cylinders)
    j["cylinders"].push_back({{"centre", pointJson(x.centre)},
                              {"radius_m", x.radius_m},
                              {"height_m", x.height_m},
                              {"colour", colourJson(x.colour)}});
  j["balls"] = json::array();
  for (const auto& x : w.balls)
    j["balls"].push_back({{"centre", pointJson(x.centre)}, {"radius_m", x.radius_m}, {"colour", colourJson(x.colour)}});
  const Lighting& l = w.light;
  j["light"] = {{"direction", {l.direction.x(), l.direction.y(), l.direction.z()}},
                {"ambient", l.ambient},
                {"diffuse", l.diffuse},
                {"brightness", l.brightness},
                {"shadows", l.shadows},
                {"softness_m", l.softness_m}};
  j["noise_sigma"] = w.noiseSigma;
  const CameraModel& c = s.camera;
  j["camera"] = {{"name", c.name},
                 {"width", c.width},
                 {"height", c.height},
                 {"fx", c.fx},
                 {"fy", c.fy},
                 {"cx", c.cx},
                 {"cy", c.cy},
                 {"dist", c.dist},
                 {"mount",
                  {{"height_m", c.mount.height_m},
                   {"pitch_deg", c.mount.pitch_deg},
                   {"roll_deg", c.mount.roll_deg},
                   {"yaw_deg", c.mount.yaw_deg},
                   {"x_m", c.mount.x_m},
                   {"y_m", c.mount.y_m}}}};
  const RobotSpec& r = s.robot;
  j["robot"] = {{"radius_m", r.radius_m},         {"max_v_mps", r.maxV_mps},
                {"max_w_radps", r.maxW_radps},    {"max_acc_mps2", r.maxAcc_mps2},
                {"max_wacc_radps2", r.maxWAcc_radps2}, {"odom_noise_v", r.odomNoiseV},
                {"odom_noise_w", r.odomNoiseW}};
  j["start"] = {{"x_m", s.start.x_m}, {"y_m", s.start.y_m}, {"theta_deg", s.start.theta_rad / kDeg}};
  return j.dump(2) + "\n";
}

}  // namespace sightline::sim
