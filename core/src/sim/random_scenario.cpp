// random:SEED: random clutter in a closed room, deterministic from the seed on
// every platform (own generator and sampling, no <random> distributions, whose
// results differ between standard libraries).
#include <cmath>
#include <sstream>

#include "sightline/sim/movers.hpp"
#include "sightline/sim/world.hpp"
#include "sim/json_reader.hpp"

namespace sightline::sim {
namespace {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed ^ 0x51617e5eedull) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
  int integer(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1)); }
  cv::Vec3f colour(double lo, double hi) {
    const double r = uniform(lo, hi), g = uniform(lo, hi), b = uniform(lo, hi);
    return detail::rgb(r, g, b);
  }

 private:
  std::uint64_t s_;
};

// Floors of the built-in scenarios (texture, colours, scale), one picked per room.
Floor randomFloor(Rng& rng) {
  using detail::rgb;
  const Floor floors[] = {
      {FloorTexture::Tiles, rgb(0.74, 0.72, 0.68), rgb(0.42, 0.40, 0.38), 0.30},
      {FloorTexture::Carpet, rgb(0.36, 0.39, 0.46), rgb(0.24, 0.26, 0.32), 0.08},
      {FloorTexture::Plain, rgb(0.62, 0.62, 0.60), rgb(0.55, 0.55, 0.53), 0.5},
      {FloorTexture::Pattern, rgb(0.55, 0.20, 0.18), rgb(0.85, 0.72, 0.42), 0.25},
      {FloorTexture::Checker, rgb(0.70, 0.70, 0.68), rgb(0.35, 0.35, 0.36), 0.40},
      {FloorTexture::Plain, rgb(0.56, 0.50, 0.42), rgb(0.52, 0.47, 0.40), 0.5},
  };
  return floors[rng.integer(0, 5)];
}

Lighting randomLight(Rng& rng) {
  Lighting l;
  const double az = rng.uniform(-M_PI, M_PI), tilt = rng.uniform(0.1, 0.9);
  l.direction = {tilt * std::cos(az), tilt * std::sin(az), -1.0};
  l.ambient = rng.uniform(0.30, 0.50);
  l.diffuse = rng.uniform(0.40, 0.70);
  l.brightness = rng.uniform(0.55, 1.15);
  l.softness_m = rng.uniform(0.015, 0.05);
  return l;
}

// A candidate obstacle: its footprint's bounding circle and how to add it.
struct Candidate {
  Eigen::Vector2d centre;
  double reach_m = 0;
  int kind = 0;  // 0 box, 1 cylinder, 2 ball, 3 wall stub
  double a = 0, b = 0, h = 0, yaw = 0;
};

Candidate randomCandidate(Rng& rng, double W, double H) {
  Candidate c;
  const int roll = rng.integer(0, 99);
  c.kind = roll < 40 ? 0 : roll < 70 ? 1 : roll < 88 ? 2 : 3;
  c.centre = {rng.uniform(0, W), rng.uniform(0, H)};
  c.yaw = rng.uniform(-M_PI, M_PI);
  switch (c.kind) {
    case 0:
      c.a = rng.uniform(0.10, 0.60), c.b = rng.uniform(0.10, 0.60), c.h = rng.uniform(0.03, 0.60);
      c.reach_m = 0.5 * std::hypot(c.a, c.b);
      break;
    case 1:
      c.a = rng.uniform(0.015, 0.20), c.h = rng.uniform(0.20, 0.80);
      c.reach_m = c.a;
      break;
    case 2:
      c.a = rng.uniform(0.03, 0.15);
      c.reach_m = c.a;
      break;
    default:
      c.a = rng.uniform(0.5, 1.5), c.h = rng.uniform(0.3, 0.9);
      c.reach_m = 0.5 * c.a;
      break;
  }
  return c;
}

void addCandidate(World& w, const Candidate& c, const cv::Vec3f& colour) {
  switch (c.kind) {
    case 0: w.boxes.push_back({c.centre, c.a, c.b, c.h, c.yaw, colour}); break;
    case 1: w.cylinders.push_back({c.centre, c.a, c.h, colour}); break;
    case 2: w.balls.push_back({c.centre, c.a, colour}); break;
    default: {
      const Eigen::Vector2d half = 0.5 * c.a * Eigen::Vector2d(std::cos(c.yaw), std::sin(c.yaw));
      w.walls.push_back({c.centre - half, c.centre + half, c.h, colour});
    }
  }
}

}  // namespace

// Free space: every obstacle's bounding circle keeps kGap_m from the walls,
// from every other obstacle's circle and from the start's free zone (a disc
// and a lane ahead), so the robot (0.24 m wide) can pass between any two
// obstacles and the free space is connected.
Scenario randomScenario(std::uint64_t seed) {
  constexpr double kGap_m = 0.40, kStartFree_m = 0.60, kLane_m = 1.2;
  Rng rng(seed);
  Scenario s;
  std::ostringstream name;
  name << "random:" << seed;
  s.name = name.str();
  s.camera = defaultSimCamera();
  World& w = s.world;
  const double W = rng.uniform(4.0, 8.0), H = rng.uniform(4.0, 8.0);
  std::ostringstream d;
  d.precision(2);
  d << std::fixed << "Random clutter (seed " << seed << "): a closed " << W << " x " << H << " m room.";
  s.description = d.str();
  w.floor = randomFloor(rng);
  w.light = randomLight(rng);
  w.noiseSigma = rng.uniform(1.5, 3.0);
  const double wallH = rng.uniform(0.5, 1.0);
  const cv::Vec3f wallColour = rng.colour(0.65, 0.90);
  w.walls.push_back({{0, 0}, {W, 0}, wallH, wallColour});
  w.walls.push_back({{W, 0}, {W, H}, wallH, wallColour});
  w.walls.push_back({{W, H}, {0, H}, wallH, wallColour});
  w.walls.push_back({{0, H}, {0, 0}, wallH, wallColour});
  // Start: anywhere 0.8 m inside the walls, heading toward the room's centre (± 60 deg).
  s.start.x_m = rng.uniform(0.8, W - 0.8);
  s.start.y_m = rng.uniform(0.8, H - 0.8);
  s.start.theta_rad =
      wrapAngle(std::atan2(0.5 * H - s.start.y_m, 0.5 * W - s.start.x_m) + rng.uniform(-M_PI / 3, M_PI / 3));
  const Eigen::Vector2d start(s.start.x_m, s.start.y_m), ahead(std::cos(s.start.theta_rad), std::sin(s.start.theta_rad));
  const int wanted = static_cast<int>(std::lround(W * H / 3.0)) + rng.integer(2, 6);
  std::vector<Candidate> placed;
  for (int attempt = 0; attempt < 400 && static_cast<int>(placed.size()) < wanted; ++attempt) {
    const Candidate c = randomCandidate(rng, W, H);
    const cv::Vec3f colour = rng.colour(0.05, 0.95);
    bool ok = c.centre.x() - c.reach_m > kGap_m && c.centre.x() + c.reach_m < W - kGap_m &&
              c.centre.y() - c.reach_m > kGap_m && c.centre.y() + c.reach_m < H - kGap_m;
    const Eigen::Vector2d rel = c.centre - start;
    const double along = std::clamp(rel.dot(ahead), 0.0, kLane_m);
    ok = ok && (rel - along * ahead).norm() - c.reach_m > kStartFree_m * 0.75 && rel.norm() - c.reach_m > kStartFree_m;
    for (const auto& p : placed) ok = ok && (p.centre - c.centre).norm() - p.reach_m - c.reach_m > kGap_m;
    if (!ok) continue;
    placed.push_back(c);
    addCandidate(w, c, colour);
  }
  return s;
}

}  // namespace sightline::sim
