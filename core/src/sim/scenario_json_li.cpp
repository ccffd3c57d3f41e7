#include "sim/scenario_json_li.hpp"

#include <cmath>
#include <stdexcept>

namespace sightline::sim::detail {

namespace {

json colour(const cv::Vec3f& bgr) { return json::array({bgr[2], bgr[1], bgr[0]}); }

void parseRig(ObjectReader& r, LaserRig& g) {
  const json* j = r.get("laser_rig");
  if (!j) return;
  ObjectReader o(*j, "laser_rig");
  g.enabled = o.boolean("enabled", true);
  g.spacing_m = o.positive("spacing_m", g.spacing_m);
  g.x_m = o.num("x_m", g.x_m);
  g.y_m = o.num("y_m", g.y_m);
  g.zLow_m = o.positive("z_low_m", g.zLow_m);
  g.zHigh_m = o.positive("z_high_m", g.zHigh_m);
  g.pitch_deg = o.range("pitch_deg", g.pitch_deg, 0, 90);
  g.yaw_deg = o.range("yaw_deg", g.yaw_deg, -45, 45);
  g.spotRadius_m = o.positive("spot_radius_m", g.spotRadius_m);
  g.colour = o.colour("colour", g.colour);
  g.gain = o.range("gain", g.gain, 0.01, 10);
  o.finish();
  const std::string bad = g.validate();
  if (!bad.empty()) throw std::runtime_error(bad);
}

void parseOverheadCam(ObjectReader& o, CameraModel& cam) {
  const int width = o.integer("width", 640, 8, 8192), height = o.integer("height", 480, 8, 8192);
  cam = CameraModel::withFov(width, height, o.range("hfov_deg", 60.0, 1, 170));
  cam.name = "overhead";
  cam.fx = o.positive("fx", cam.fx);
  cam.fy = o.positive("fy", cam.fy);
  cam.cx = o.num("cx", cam.cx);
  cam.cy = o.num("cy", cam.cy);
  Mount& m = cam.mount;
  m.x_m = o.num("x_m", 0);
  m.y_m = o.num("y_m", 0);
  m.height_m = o.positive("height_m", 2.8);
  m.pitch_deg = o.range("pitch_deg", 45, 1, 90);
  m.yaw_deg = o.range("yaw_deg", 0, -180, 180);
}

void parseOverhead(ObjectReader& r, OverheadCamera& c) {
  const json* j = r.get("overhead_camera");
  if (!j) return;
  ObjectReader o(*j, "overhead_camera");
  c.enabled = o.boolean("enabled", true);
  parseOverheadCam(o, c.camera);
  c.leftWall_m = o.num("left_wall_m", c.leftWall_m);
  c.tileX_m = o.num("tile_x_m", c.tileX_m);
  c.tileY_m = o.num("tile_y_m", c.tileY_m);
  c.tileLength_m = o.positive("tile_length_m", c.tileLength_m);
  c.tileWidth_m = o.positive("tile_width_m", c.tileWidth_m);
  c.padSize_m = o.positive("pad_size_m", c.padSize_m);
  c.padColour = o.colour("pad_colour", c.padColour);
  c.markerColour = o.colour("marker_colour", c.markerColour);
  o.finish();
}

}  // namespace

void parseLiFields(ObjectReader& r, Scenario& s) {
  parseRig(r, s.laserRig);
  parseOverhead(r, s.overhead);
}

void liFieldsJson(const Scenario& s, json& j) {
  const LaserRig& g = s.laserRig;
  if (g.enabled)
    j["laser_rig"] = {{"spacing_m", g.spacing_m}, {"x_m", g.x_m},         {"y_m", g.y_m},
                      {"z_low_m", g.zLow_m},       {"z_high_m", g.zHigh_m}, {"pitch_deg", g.pitch_deg},
                      {"yaw_deg", g.yaw_deg},      {"spot_radius_m", g.spotRadius_m},
                      {"colour", colour(g.colour)}, {"gain", g.gain}};
  const OverheadCamera& c = s.overhead;
  if (c.enabled) {
    const CameraModel& k = c.camera;
    j["overhead_camera"] = {{"width", k.width},         {"height", k.height},          {"fx", k.fx},
                            {"fy", k.fy},               {"cx", k.cx},                  {"cy", k.cy},
                            {"x_m", k.mount.x_m},       {"y_m", k.mount.y_m},          {"height_m", k.mount.height_m},
                            {"pitch_deg", k.mount.pitch_deg}, {"yaw_deg", k.mount.yaw_deg},
                            {"left_wall_m", c.leftWall_m}, {"tile_x_m", c.tileX_m},    {"tile_y_m", c.tileY_m},
                            {"tile_length_m", c.tileLength_m}, {"tile_width_m", c.tileWidth_m},
                            {"pad_size_m", c.padSize_m}, {"pad_colour", colour(c.padColour)},
                            {"marker_colour", colour(c.markerColour)}};
  }
}

}  // namespace sightline::sim::detail
