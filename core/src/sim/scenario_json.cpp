// Scenario JSON: the one reader (files and the embedded built-ins) and the writer.
// Format: docs in resources/scenarios/README.md.
#include <cmath>

#include "sightline/sim/movers.hpp"
#include "sightline/sim/sim_robot.hpp"
#include "sightline/sim/world.hpp"
#include "sim/json_reader.hpp"
#include "sim/scenario_json_li.hpp"

namespace sightline::sim {
namespace detail {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::optional<FloorTexture> textureFromName(const std::string& n) {
  for (FloorTexture t : {FloorTexture::Plain, FloorTexture::Tiles, FloorTexture::Carpet, FloorTexture::Checker,
                         FloorTexture::Pattern})
    if (n == floorTextureName(t)) return t;
  return std::nullopt;
}

void parseFloor(ObjectReader& r, Floor& floor) {
  const json* f = r.get("floor");
  if (!f) return;
  ObjectReader fr(*f, "floor");
  const std::string tex = fr.string("texture", floorTextureName(floor.texture));
  const auto t = textureFromName(tex);
  if (!t) throw std::runtime_error("floor.texture must be one of plain, tiles, carpet, checker, pattern");
  floor.texture = *t;
  floor.colour = fr.colour("colour", floor.colour);
  floor.colour2 = fr.colour("colour2", floor.colour2);
  floor.scale_m = fr.positive("scale_m", floor.scale_m);
  fr.finish();
}

// Walls: "rooms" (four walls each: min, max corners) first, then "walls".
void parseWalls(ObjectReader& r, World& w) {
  forEachIn(r, "rooms", [&](ObjectReader& o) {
    const Eigen::Vector2d lo = o.point("min"), hi = o.point("max");
    if (!(hi.x() > lo.x() && hi.y() > lo.y())) throw std::runtime_error(o.path("max") + " must exceed min in x and y");
    const double h = o.positive("height_m", 0.5);
    const cv::Vec3f c = o.colour("colour", Wall{}.colour);
    const double x0 = lo.x(), y0 = lo.y(), x1 = hi.x(), y1 = hi.y();
    w.walls.push_back({{x0, y0}, {x1, y0}, h, c});
    w.walls.push_back({{x1, y0}, {x1, y1}, h, c});
    w.walls.push_back({{x1, y1}, {x0, y1}, h, c});
    w.walls.push_back({{x0, y1}, {x0, y0}, h, c});
  });
  forEachIn(r, "walls", [&](ObjectReader& o) {
    Wall x;
    x.a = o.point("a");
    x.b = o.point("b");
    if ((x.a - x.b).norm() < 1e-6) throw std::runtime_error(o.path("b") + " must differ from a");
    x.height_m = o.positive("height_m", x.height_m);
    x.colour = o.colour("colour", x.colour);
    w.walls.push_back(x);
  });
}

// Boxes, cylinders (after the four of each "legs" group: a table or chair), balls.
void parseSolids(ObjectReader& r, World& w) {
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
  forEachIn(r, "legs", [&](ObjectReader& o) {
    const Eigen::Vector2d c = o.point("centre");
    const double sx = o.positive("sx_m", 0.5), sy = o.positive("sy_m", 0.5);
    Cylinder leg;
    leg.radius_m = o.positive("radius_m", 0.02);
    leg.height_m = o.positive("height_m", 0.7);
    leg.colour = o.colour("colour", leg.colour);
    for (double dx : {-0.5 * sx, 0.5 * sx})
      for (double dy : {-0.5 * sy, 0.5 * sy}) {
        leg.centre = {c.x() + dx, c.y() + dy};
        w.cylinders.push_back(leg);
      }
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
}

std::vector<Eigen::Vector2d> parsePath(ObjectReader& o) {
  const json* p = o.get("path");
  if (!p) return {};
  if (!p->is_array() || p->size() < 2) throw std::runtime_error(o.path("path") + " must be an array of at least 2 [x, y] points");
  std::vector<Eigen::Vector2d> out;
  for (size_t i = 0; i < p->size(); ++i) {
    const std::string where = o.path("path") + "[" + std::to_string(i) + "]";
    const json& q = (*p)[i];
    if (!q.is_array() || q.size() != 2) throw std::runtime_error(where + " must be [x, y]");
    out.emplace_back(requireFinite(q[0], where + "[0]"), requireFinite(q[1], where + "[1]"));
    if (i > 0 && (out[i] - out[i - 1]).norm() < 1e-6) throw std::runtime_error(where + " repeats the previous point");
  }
  return out;
}

void parseMovers(ObjectReader& r, World& w) {
  forEachIn(r, "movers", [&](ObjectReader& o) {
    Mover m;
    const std::string shape = o.string("shape", "ball");
    bool known = false;
    for (MoverShape s : {MoverShape::Ball, MoverShape::Cylinder, MoverShape::Box, MoverShape::Person})
      if (shape == moverShapeName(s)) m.shape = s, known = true;
    if (!known) throw std::runtime_error(o.path("shape") + " must be one of ball, cylinder, box, person");
    m.radius_m = o.positive("radius_m", m.shape == MoverShape::Person ? 0.06 : m.radius_m);
    m.height_m = o.positive("height_m", m.shape == MoverShape::Person ? 0.85 : m.height_m);
    m.sx_m = o.positive("sx_m", m.sx_m);
    m.sy_m = o.positive("sy_m", m.sy_m);
    m.legSpacing_m = o.positive("leg_spacing_m", m.legSpacing_m);
    m.stride_m = o.nonNegative("stride_m", m.stride_m);
    m.colour = o.colour("colour", m.colour);
    m.path = parsePath(o);
    if (m.path.empty()) {
      m.motion = MoverMotion::Bounce;
      m.position = o.point("position");
      const auto v = o.numbers("velocity_mps", 2, true);
      m.velocity_mps = {v[0], v[1]};
      if (m.velocity_mps.norm() > 5) throw std::runtime_error(o.path("velocity_mps") + " must be at most 5 m/s");
    } else {
      m.motion = MoverMotion::Path;
      if (o.has("position") || o.has("velocity_mps"))
        throw std::runtime_error(o.path("path") + " replaces position and velocity_mps (give one or the other)");
      m.position = m.path.front();
      m.speed_mps = o.range("speed_mps", m.speed_mps, 0, 5);
      m.loop = o.boolean("loop", m.loop);
      m.yield_m = o.nonNegative("yield_m", m.yield_m);
    }
    w.movers.push_back(m);
  });
}

void parseLight(ObjectReader& r, World& w) {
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
}

void parseMount(ObjectReader& cr, Mount& mount) {
  const json* m = cr.get("mount");
  if (!m) return;
  ObjectReader mr(*m, "camera.mount");
  mount.height_m = mr.positive("height_m", mount.height_m);
  mount.pitch_deg = mr.range("pitch_deg", mount.pitch_deg, -90, 90);
  mount.roll_deg = mr.range("roll_deg", mount.roll_deg, -180, 180);
  mount.yaw_deg = mr.range("yaw_deg", mount.yaw_deg, -180, 180);
  mount.x_m = mr.num("x_m", mount.x_m);
  mount.y_m = mr.num("y_m", mount.y_m);
  mr.finish();
}

void parseCamera(ObjectReader& r, CameraModel& cam) {
  const json* c = r.get("camera");
  if (!c) return;
  ObjectReader cr(*c, "camera");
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
  parseMount(cr, cam.mount);
  cr.finish();
}

void parseRobotAndStart(ObjectReader& r, Scenario& s) {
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
}

// Farthest reach of a mover's footprint from its centre.
double moverReach(const Mover& m) {
  switch (m.shape) {
    case MoverShape::Box: return 0.5 * std::hypot(m.sx_m, m.sy_m);
    case MoverShape::Person: return std::hypot(0.5 * m.legSpacing_m, 0.5 * m.stride_m) + m.radius_m;
    default: return m.radius_m;
  }
}

// Movers must start clear of the robot and of the static world, and a path
// must not run through a static obstacle (the walker would walk through it).
void checkMovers(const Scenario& s) {
  const Eigen::Vector2d start(s.start.x_m, s.start.y_m);
  for (size_t i = 0; i < s.world.movers.size(); ++i) {
    const Mover& m = s.world.movers[i];
    const std::string where = "movers[" + std::to_string(i) + "]";
    const double reach = moverReach(m);
    if ((m.position - start).norm() < reach + s.robot.radius_m + 0.05)
      throw std::runtime_error(where + " starts on the robot's start pose");
    std::vector<Eigen::Vector2d> probe{m.position};
    const size_t n = m.path.size(), segments = m.loop ? n : (n > 0 ? n - 1 : 0);
    for (size_t k = 0; k < segments; ++k) {
      const Eigen::Vector2d a = m.path[k], b = m.path[(k + 1) % n];
      const int steps = static_cast<int>(std::ceil((b - a).norm() / 0.05));
      for (int j = 0; j <= steps; ++j) probe.push_back(a + (b - a) * (double(j) / steps));
    }
    for (const auto& p : probe)
      if (staticObstacleDistance(s.world, p) < reach) {
        std::ostringstream msg;
        msg << where << (m.motion == MoverMotion::Path ? ".path runs" : " starts") << " through an obstacle near ("
            << p.x() << ", " << p.y() << ")";
        throw std::runtime_error(msg.str());
      }
  }
}

Scenario parseScenario(const json& root) {
  Scenario s;
  s.camera = defaultSimCamera();
  ObjectReader r(root, "");
  s.name = r.string("name", "unnamed");
  s.description = r.string("description", "");
  parseFloor(r, s.world.floor);
  parseWalls(r, s.world);
  parseSolids(r, s.world);
  parseMovers(r, s.world);
  parseLight(r, s.world);
  parseCamera(r, s.camera);
  parseRobotAndStart(r, s);
  parseLiFields(r, s);  // seed 001: laser_rig, overhead_camera
  r.finish();
  return s;
}

json colourJson(const cv::Vec3f& bgr) {
  auto round4 = [](float v) { return std::round(static_cast<double>(v) * 1e4) / 1e4; };
  return json::array({round4(bgr[2]), round4(bgr[1]), round4(bgr[0])});
}
json pointJson(const Eigen::Vector2d& p) { return json::array({p.x(), p.y()}); }

json staticJson(const World& w) {
  json j;
  j["walls"] = json::array();
  for (const auto& x : w.walls)
    j["walls"].push_back(
        {{"a", pointJson(x.a)}, {"b", pointJson(x.b)}, {"height_m", x.height_m}, {"colour", colourJson(x.colour)}});
  j["boxes"] = json::array();
  for (const auto& x : w.boxes)
    j["boxes"].push_back({{"centre", pointJson(x.centre)}, {"sx_m", x.sx_m}, {"sy_m", x.sy_m}, {"sz_m", x.sz_m},
                          {"yaw_deg", x.yaw_rad / kDeg}, {"colour", colourJson(x.colour)}});
  j["cylinders"] = json::array();
  for (const auto& x : w.cylinders)
    j["cylinders"].push_back({{"centre", pointJson(x.centre)}, {"radius_m", x.radius_m}, {"height_m", x.height_m},
                              {"colour", colourJson(x.colour)}});
  j["balls"] = json::array();
  for (const auto& x : w.balls)
    j["balls"].push_back({{"centre", pointJson(x.centre)}, {"radius_m", x.radius_m}, {"colour", colourJson(x.colour)}});
  return j;
}

json moverJson(const Mover& m) {
  json j = {{"shape", moverShapeName(m.shape)}, {"radius_m", m.radius_m}, {"height_m", m.height_m},
            {"sx_m", m.sx_m}, {"sy_m", m.sy_m}, {"leg_spacing_m", m.legSpacing_m}, {"stride_m", m.stride_m},
            {"colour", colourJson(m.colour)}};
  if (m.motion == MoverMotion::Bounce) {
    j["position"] = pointJson(m.position);
    j["velocity_mps"] = pointJson(m.velocity_mps);
  } else {
    j["path"] = json::array();
    for (const auto& p : m.path) j["path"].push_back(pointJson(p));
    j["speed_mps"] = m.speed_mps;
    j["loop"] = m.loop;
    j["yield_m"] = m.yield_m;
  }
  return j;
}

json cameraJson(const CameraModel& c) {
  return {{"name", c.name}, {"width", c.width}, {"height", c.height}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx},
          {"cy", c.cy}, {"dist", c.dist},
          {"mount",
           {{"height_m", c.mount.height_m}, {"pitch_deg", c.mount.pitch_deg}, {"roll_deg", c.mount.roll_deg},
            {"yaw_deg", c.mount.yaw_deg}, {"x_m", c.mount.x_m}, {"y_m", c.mount.y_m}}}};
}

}  // namespace
}  // namespace detail

std::optional<Scenario> parseScenarioJson(const std::string& text, std::string& error) {
  detail::json root;
  try {
    root = detail::json::parse(text);
  } catch (const detail::json::exception& e) {  // parse_error, and out_of_range for a number like 1e999
    error = std::string("not valid JSON: ") + e.what();
    return std::nullopt;
  }
  try {
    Scenario s = detail::parseScenario(root);
    if (discCollides(s.world, s.start.x_m, s.start.y_m, s.robot.radius_m)) {
      error = "start: the robot's footprint overlaps an obstacle";
      return std::nullopt;
    }
    detail::checkMovers(s);
    error.clear();
    return s;
  } catch (const std::exception& e) {
    error = e.what();
    return std::nullopt;
  }
}

std::string scenarioToJson(const Scenario& s) {
  using detail::colourJson;
  const World& w = s.world;
  detail::json j = detail::staticJson(w);
  j["name"] = s.name;
  j["description"] = s.description;
  j["floor"] = {{"texture", floorTextureName(w.floor.texture)}, {"colour", colourJson(w.floor.colour)},
                {"colour2", colourJson(w.floor.colour2)}, {"scale_m", w.floor.scale_m}};
  if (!w.movers.empty()) {
    j["movers"] = detail::json::array();
    for (const auto& m : w.movers) j["movers"].push_back(detail::moverJson(m));
  }
  const Lighting& l = w.light;
  j["light"] = {{"direction", {l.direction.x(), l.direction.y(), l.direction.z()}}, {"ambient", l.ambient},
                {"diffuse", l.diffuse}, {"brightness", l.brightness}, {"shadows", l.shadows},
                {"softness_m", l.softness_m}};
  j["noise_sigma"] = w.noiseSigma;
  j["camera"] = detail::cameraJson(s.camera);
  const RobotSpec& r = s.robot;
  j["robot"] = {{"radius_m", r.radius_m},         {"max_v_mps", r.maxV_mps},
                {"max_w_radps", r.maxW_radps},    {"max_acc_mps2", r.maxAcc_mps2},
                {"max_wacc_radps2", r.maxWAcc_radps2}, {"odom_noise_v", r.odomNoiseV},
                {"odom_noise_w", r.odomNoiseW}};
  j["start"] = {{"x_m", s.start.x_m}, {"y_m", s.start.y_m}, {"theta_deg", s.start.theta_rad / detail::kDeg}};
  detail::liFieldsJson(s, j);
  return j.dump(2) + "\n";
}

}  // namespace sightline::sim
