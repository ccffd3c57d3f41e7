#pragma once
// Internals of the ray-casting renderer (renderer.cpp: per-frame tracing and
// shading; render_setup.cpp: rays, primitives, light maps, noise tables).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/sim/movers.hpp"
#include "sightline/sim/renderer.hpp"

namespace sightline::sim::render {

constexpr int kTile = 16;
constexpr double kNoiseTableSigma = 32.0;  // standard deviation of the int8 noise table
constexpr float kInf = std::numeric_limits<float>::infinity();

inline std::uint32_t hash3(std::int32_t x, std::int32_t y, std::uint32_t s) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 0x8da6b343u ^ static_cast<std::uint32_t>(y) * 0xd8163841u ^
                    s * 0xcb1ab31fu;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}
inline float hash01(std::int32_t x, std::int32_t y, std::uint32_t s) {
  return static_cast<float>(hash3(x, y, s) >> 8) * (1.0f / 16777216.0f);
}
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

constexpr int kLattice = 512;
// 512 x 512 random bytes for value noise (render_setup.cpp).
extern const std::uint8_t* const kLat;

// Value noise in [0,1]: lattice values, smoothstep interpolation; `seed`
// shifts the lattice so that octaves are uncorrelated.
// floor() without SSE4.1's roundss (the default x86-64 target lacks it).
inline std::int32_t ifloor(float x) {
  const auto i = static_cast<std::int32_t>(x);
  return i - (x < static_cast<float>(i) ? 1 : 0);
}
inline float ffloor(float x) { return static_cast<float>(ifloor(x)); }

inline float valueNoise(float x, float y, std::uint32_t seed) {
  const std::uint8_t* lat = kLat;
  const std::int32_t jx = ifloor(x), jy = ifloor(y);
  const float fx = static_cast<float>(jx), fy = static_cast<float>(jy);
  const auto ix = jx + static_cast<std::int32_t>(seed * 131u), iy = jy + static_cast<std::int32_t>(seed * 71u);
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  constexpr int mask = kLattice - 1;
  const std::uint8_t* r0 = lat + (iy & mask) * kLattice;
  const std::uint8_t* r1 = lat + ((iy + 1) & mask) * kLattice;
  const float a = r0[ix & mask], b = r0[(ix + 1) & mask], c = r1[ix & mask], d = r1[(ix + 1) & mask];
  const float top = a + (b - a) * tx, bot = c + (d - c) * tx;
  return (top + (bot - top) * ty) * (1.0f / 255.0f);
}

// An octave's contribution fades to its mean once the pixel footprint `w` is
// comparable with its scale (cheap anti-aliasing).
inline float fade(float w, float scale) { return std::clamp(1.5f - 2.0f * w / scale, 0.0f, 1.0f); }

// Box-filtered pulse train: coverage of [k, k+g) over [u - w/2, u + w/2].
inline float pulseIntegral(float x, float g) {
  const float f = ffloor(x);
  return f * g + std::min(x - f, g);
}
inline float filteredPulse(float u, float g, float w) {
  if (w < 1e-4f) {
    const float f = u - ffloor(u);
    return f < g ? 1.0f : 0.0f;
  }
  return (pulseIntegral(u + 0.5f * w, g) - pulseIntegral(u - 0.5f * w, g)) / w;
}

inline cv::Vec3f mix(const cv::Vec3f& a, const cv::Vec3f& b, float t) { return a + (b - a) * t; }

// World-fixed primitive used for rendering; walls are split into short pieces
// so that culling stays tight.
struct Prim {
  enum Kind : std::uint8_t { WallK, BoxK, CylK, BallK } kind;
  std::uint16_t id;
  cv::Vec3f colour;
  double ax = 0, ay = 0, bx = 0, by = 0;   // wall piece
  double cx = 0, cy = 0, hx = 0, hy = 0;   // box / cylinder / ball centre; box half sizes
  double yaw = 0, r = 0, height = 0;
  double sx = 0, sy = 0, sz = 0, sr = 0;   // bounding sphere (world)
};

// A primitive moved into the camera-centred robot frame for one frame.
struct LocalPrim {
  Prim::Kind kind;
  std::uint16_t id;
  cv::Vec3f colour;
  float p0, p1, p2, p3;  // wall: A, E | box: origin in box frame, cos, sin | cyl: centre, c | ball: centre, c
  float p4, p5;          // box: half sizes | ball: z, r
  float z0, z1;          // height range relative to the camera
  float bx, by, bz, br;  // bounding sphere relative to the camera
};

struct TileCone {
  float ax, ay, az, cosH, sinH, maxFloorH;
};

// Tiles are culled in groups of kGroup x kGroup: a group's cone contains all its
// tiles' cones, so a group's object list is a superset of each tile's.
constexpr int kGroup = 4;

// The light's geometry for floor shadows.
struct LightGeom {
  Eigen::Vector3d dir;      // unit, pointing down
  double horiz, rise;       // horizontal length of dir; height gained per horizontal metre toward the light
  double sdx, sdy;          // horizontal unit direction of travel
  explicit LightGeom(const Lighting& L);
};

// A small floor light-factor map around one moving obstacle, made per frame:
// multiplies the static light map (1 = unchanged).
struct ShadePatch {
  float x0 = 0, y0 = 0, invCell = 1;
  cv::Mat1f factor;
  float at(float x, float y) const;
};

// Gaussian samples for the sensor noise (fixed seed: the same table everywhere).
const std::vector<std::int8_t>& gaussianNoiseTable();
bool footprintInterval(const Prim& p, double ox, double oy, double dx, double dy, double& tin, double& tout);
double footprintDistance(const Prim& p, double x, double y);

}  // namespace sightline::sim::render

namespace sightline::sim {

struct Renderer::Impl {
  using Prim = render::Prim;
  World world;
  CameraModel cam;
  int W = 0, H = 0, tilesX = 0, tilesY = 0;
  float camH = 0;
  // Per pixel, robot frame, horizontal parametrisation P = h * (ux, uy, s) from the camera.
  std::vector<float> ux, uy, s, invS, q, kd, hF, fpx, fpy, fw, vig;
  std::vector<render::TileCone> tiles;
  int groupsX = 0, groupsY = 0;
  std::vector<render::TileCone> groups;  // cones containing kGroup x kGroup tiles' cones
  std::vector<Prim> prims;  // the static world
  // Floor light map (ambient with contact darkening + diffuse with soft shadows).
  cv::Mat1f light;
  double lx0 = 0, ly0 = 0, cell = 0.01;
  float flx0 = 0, fly0 = 0, invCell = 100;  // float copies for the per-pixel lookup
  float lightDefault = 1;
  // The light map's data for the per-pixel lookup (null without a map); the
  // bounds as floats, as `gx < light.cols - 1` converts them.
  const float* lightData = nullptr;
  std::size_t lightStride = 0;
  float lightMaxGx = 0, lightMaxGy = 0;
  float invScale = 1;  // 1 / floor.scale_m
  cv::Vec3f skyTop, skyBottom;
  const std::vector<std::int8_t>* noiseTable = nullptr;  // fixed Gaussian samples, sd kNoiseTableSigma
  std::uint16_t firstMoverId = 1;   // object id of world.movers[0]
  std::vector<MoverPose> moverStart;  // poses used when render() is given none
  bool scalarReference = false;       // every pixel through the per-pixel path (tests)

  void buildRays();
  void buildTiles(const std::vector<Eigen::Vector3f>& ray3);
  void buildGroups();
  void buildPrims();
  void buildLightMap();
  // The movers' primitives at their poses for one frame.
  std::vector<Prim> moverPrims(const std::vector<MoverPose>& poses) const;
  // Shadow and contact-darkening patches of the movers' primitives (one per mover).
  std::vector<render::ShadePatch> moverShade(const std::vector<Prim>& moverPrims) const;
  float floorLight(float x, float y) const;
  template <FloorTexture T>
  cv::Vec3f floorTexture(float x, float y, float w) const;
};

}  // namespace sightline::sim
