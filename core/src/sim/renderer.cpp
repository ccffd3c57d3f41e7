// Ray-casting renderer.
//
// Speed (>= 30 frames/s at 640x480 on one core) comes from:
//  - per-pixel rays precomputed once in the robot frame (the camera is fixed on
//    the robot), so a frame only moves the few objects into the robot frame;
//  - walls, boxes and cylinders are vertical prisms: the ray's horizontal
//    projection is intersected in 2-D, then the hit height is checked;
//  - per 16x16 tile, a bounding cone of its rays culls objects outside the
//    view, and the tile's furthest floor point culls objects behind the floor;
//  - floor shadows and contact darkening are baked once into a floor light map;
//  - hash-based value noise for textures and sensor noise, floats per pixel,
//    no allocation per pixel.
#include "sightline/sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace sightline::sim {
namespace {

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

// Lattice of random bytes for value noise (a table read is cheaper than a
// hash per lattice corner); 512 x 512, generated once from a fixed seed.
constexpr int kLattice = 512;
const std::uint8_t* noiseLattice() {
  static const std::vector<std::uint8_t> table = [] {
    std::vector<std::uint8_t> t(kLattice * kLattice);
    for (int y = 0; y < kLattice; ++y)
      for (int x = 0; x < kLattice; ++x) t[static_cast<size_t>(y) * kLattice + x] = static_cast<std::uint8_t>(hash3(x, y, 99) >> 24);
    return t;
  }();
  return table.data();
}

// Value noise in [0,1]: lattice values, smoothstep interpolation; `seed`
// shifts the lattice so that octaves are uncorrelated.
// floor() without SSE4.1's roundss (the default x86-64 target lacks it).
inline std::int32_t ifloor(float x) {
  const auto i = static_cast<std::int32_t>(x);
  return i - (x < static_cast<float>(i) ? 1 : 0);
}
inline float ffloor(float x) { return static_cast<float>(ifloor(x)); }

const std::uint8_t* const kLat = noiseLattice();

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

// Gaussian samples for the sensor noise, made once per process by Box-Muller from
// a fixed-seed generator: the same table on every machine.
const std::vector<std::int8_t>& gaussianNoiseTable() {
  static const std::vector<std::int8_t> table = [] {
    std::vector<std::int8_t> t(1u << 20);
    std::uint64_t st = 0x5157;
    auto toInt8 = [](double x) { return static_cast<std::int8_t>(std::clamp(std::lround(x), -127L, 127L)); };
    for (size_t k = 0; k < t.size(); k += 2) {
      st = splitmix64(st);
      const double u1 = (static_cast<double>(st >> 11) + 1.0) / 9007199254740993.0;
      st = splitmix64(st);
      const double u2 = static_cast<double>(st >> 11) / 9007199254740992.0;
      const double r = kNoiseTableSigma * std::sqrt(-2.0 * std::log(u1));
      t[k] = toInt8(r * std::cos(2 * M_PI * u2));
      t[k + 1] = toInt8(r * std::sin(2 * M_PI * u2));
    }
    return t;
  }();
  return table;
}

struct TileCone {
  float ax, ay, az, cosH, sinH, maxFloorH;
};

}  // namespace

struct Renderer::Impl {
  World world;
  CameraModel cam;
  int W = 0, H = 0, tilesX = 0, tilesY = 0;
  float camH = 0;
  // Per pixel, robot frame, horizontal parametrisation P = h * (ux, uy, s) from the camera.
  std::vector<float> ux, uy, s, invS, q, kd, hF, fpx, fpy, fw, vig;
  std::vector<TileCone> tiles;
  std::vector<Prim> prims;
  // Floor light map (ambient with contact darkening + diffuse with soft shadows).
  cv::Mat1f light;
  double lx0 = 0, ly0 = 0, cell = 0.01;
  float flx0 = 0, fly0 = 0, invCell = 100;  // float copies for the per-pixel lookup
  float lightDefault = 1;
  float invScale = 1;  // 1 / floor.scale_m
  cv::Vec3f skyTop, skyBottom;
  const std::vector<std::int8_t>* noiseTable = nullptr;  // fixed Gaussian samples, sd kNoiseTableSigma

  void buildRays();
  void buildPrims();
  void buildLightMap();
  float floorLight(float x, float y) const;
  cv::Vec3f floorTexture(float x, float y, float w) const;
};

void Renderer::Impl::buildRays() {
  W = cam.width;
  H = cam.height;
  const size_t n = static_cast<size_t>(W) * H;
  for (auto* v : {&ux, &uy, &s, &invS, &q, &kd, &hF, &fpx, &fpy, &fw, &vig}) v->assign(n, 0.f);
  camH = static_cast<float>(cam.mount.height_m);
  const Eigen::Matrix3d R = cam.robotFromCamera();
  const Eigen::Vector3d axis = R.col(2);
  const double pixAngle = 1.0 / std::max(cam.fx, cam.fy);
  const double rmax2 = cam.cx * cam.cx + cam.cy * cam.cy;
  std::vector<Eigen::Vector3f> ray3(n);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      // Same as CameraModel::rayInRobot, with the rotation computed once.
      const Eigen::Vector2d xn = cam.undistortPixel({static_cast<double>(u), static_cast<double>(v)});
      const Eigen::Vector3d r = (R * Eigen::Vector3d(xn.x(), xn.y(), 1.0)).normalized();
      ray3[i] = r.cast<float>();
      const double hl = std::max(std::hypot(r.x(), r.y()), 1e-6);
      ux[i] = static_cast<float>(r.x() / hl);
      uy[i] = static_cast<float>(r.y() / hl);
      const double sl = r.z() / hl;
      s[i] = static_cast<float>(sl);
      invS[i] = static_cast<float>(std::abs(sl) < 1e-6 ? (sl < 0 ? -1e6 : 1e6) : 1.0 / sl);
      q[i] = static_cast<float>(1 + sl * sl);
      kd[i] = static_cast<float>(r.dot(axis) / hl);
      if (r.z() < -1e-4) {
        const double h = cam.mount.height_m / -sl;
        hF[i] = static_cast<float>(h);
        fpx[i] = static_cast<float>(h * r.x() / hl);
        fpy[i] = static_cast<float>(h * r.y() / hl);
        // Footprint of the pixel on the floor (distance * pixel angle / grazing sine).
        fw[i] = static_cast<float>((h / hl) * pixAngle / std::max(-r.z(), 1e-3));
      } else {
        hF[i] = kInf;
      }
      const double du = u - cam.cx, dv = v - cam.cy;
      vig[i] = static_cast<float>(1.0 - 0.10 * (du * du + dv * dv) / rmax2);  // mild lens vignetting
    }
  tilesX = (W + kTile - 1) / kTile;
  tilesY = (H + kTile - 1) / kTile;
  tiles.assign(static_cast<size_t>(tilesX) * tilesY, {});
  for (int ty = 0; ty < tilesY; ++ty)
    for (int tx = 0; tx < tilesX; ++tx) {
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      float maxH = 0;
      const int u1 = std::min(W, (tx + 1) * kTile), v1 = std::min(H, (ty + 1) * kTile);
      for (int v = ty * kTile; v < v1; ++v)
        for (int u = tx * kTile; u < u1; ++u) {
          const size_t i = static_cast<size_t>(v) * W + u;
          sum += ray3[i];
          maxH = std::max(maxH, hF[i]);
        }
      const Eigen::Vector3f a = sum.normalized();
      float minCos = 1;
      for (int v = ty * kTile; v < v1; ++v)
        for (int u = tx * kTile; u < u1; ++u) minCos = std::min(minCos, a.dot(ray3[static_cast<size_t>(v) * W + u]));
      // Small margin for float rounding.
      const float halfAngle = std::acos(std::clamp(minCos, -1.0f, 1.0f)) + 1e-3f;
      tiles[static_cast<size_t>(ty) * tilesX + tx] = {a.x(), a.y(), a.z(), std::cos(halfAngle), std::sin(halfAngle),
                                                      maxH};
    }
}

void Renderer::Impl::buildPrims() {
  std::uint16_t id = 1;
  for (const auto& w : world.walls) {
    const double len = (w.b - w.a).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(len / 0.5)));
    for (int k = 0; k < pieces; ++k) {
      Prim p{};
      p.kind = Prim::WallK;
      p.id = id;
      p.colour = w.colour;
      const Eigen::Vector2d a = w.a + (w.b - w.a) * (double(k) / pieces);
      const Eigen::Vector2d b = w.a + (w.b - w.a) * (double(k + 1) / pieces);
      p.ax = a.x(), p.ay = a.y(), p.bx = b.x(), p.by = b.y();
      p.height = w.height_m;
      p.sx = 0.5 * (a.x() + b.x()), p.sy = 0.5 * (a.y() + b.y()), p.sz = 0.5 * w.height_m;
      p.sr = 0.5 * std::hypot((b - a).norm(), w.height_m);
      prims.push_back(p);
    }
    ++id;
  }
  for (const auto& b : world.boxes) {
    Prim p{};
    p.kind = Prim::BoxK;
    p.id = id++;
    p.colour = b.colour;
    p.cx = b.centre.x(), p.cy = b.centre.y(), p.hx = 0.5 * b.sx_m, p.hy = 0.5 * b.sy_m;
    p.yaw = b.yaw_rad, p.height = b.sz_m;
    p.sx = p.cx, p.sy = p.cy, p.sz = 0.5 * b.sz_m;
    p.sr = 0.5 * std::sqrt(b.sx_m * b.sx_m + b.sy_m * b.sy_m + b.sz_m * b.sz_m);
    prims.push_back(p);
  }
  for (const auto& c : world.cylinders) {
    Prim p{};
    p.kind = Prim::CylK;
    p.id = id++;
    p.colour = c.colour;
    p.cx = c.centre.x(), p.cy = c.centre.y(), p.r = c.radius_m, p.height = c.height_m;
    p.sx = p.cx, p.sy = p.cy, p.sz = 0.5 * c.height_m;
    p.sr = std::hypot(c.radius_m, 0.5 * c.height_m);
    prims.push_back(p);
  }
  for (const auto& b : world.balls) {
    Prim p{};
    p.kind = Prim::BallK;
    p.id = id++;
    p.colour = b.colour;
    p.cx = b.centre.x(), p.cy = b.centre.y(), p.r = b.radius_m, p.height = 2 * b.radius_m;
    p.sx = p.cx, p.sy = p.cy, p.sz = b.radius_m, p.sr = b.radius_m;
    prims.push_back(p);
  }
}

namespace {

// Horizontal interval [tin, tout] of a 2-D ray (origin o, unit direction d)
// inside a primitive's footprint; false if it misses.
bool footprintInterval(const Prim& p, double ox, double oy, double dx, double dy, double& tin, double& tout) {
  switch (p.kind) {
    case Prim::WallK: {
      const double ex = p.bx - p.ax, ey = p.by - p.ay;
      const double den = dx * ey - dy * ex;
      if (std::abs(den) < 1e-12) return false;
      const double ax = p.ax - ox, ay = p.ay - oy;
      const double t = (ax * ey - ay * ex) / den, f = (ax * dy - ay * dx) / den;
      if (f < 0 || f > 1) return false;
      tin = tout = t;
      return true;
    }
    case Prim::BoxK: {
      const double c = std::cos(p.yaw), s = std::sin(p.yaw);
      const double lx = c * (ox - p.cx) + s * (oy - p.cy), ly = -s * (ox - p.cx) + c * (oy - p.cy);
      const double ldx = c * dx + s * dy, ldy = -s * dx + c * dy;
      tin = -1e30, tout = 1e30;
      for (int k = 0; k < 2; ++k) {
        const double o = k ? ly : lx, d = k ? ldy : ldx, h = k ? p.hy : p.hx;
        if (std::abs(d) < 1e-12) {
          if (std::abs(o) > h) return false;
          continue;
        }
        double t0 = (-h - o) / d, t1 = (h - o) / d;
        if (t0 > t1) std::swap(t0, t1);
        tin = std::max(tin, t0), tout = std::min(tout, t1);
      }
      return tin <= tout;
    }
    case Prim::CylK:
    case Prim::BallK: {
      const double cx = p.cx - ox, cy = p.cy - oy;
      const double b = cx * dx + cy * dy, c = cx * cx + cy * cy - p.r * p.r;
      const double disc = b * b - c;
      if (disc < 0) return false;
      tin = b - std::sqrt(disc), tout = b + std::sqrt(disc);
      return true;
    }
  }
  return false;
}

double pointSegDist(double px, double py, double ax, double ay, double bx, double by) {
  const double ex = bx - ax, ey = by - ay, l2 = ex * ex + ey * ey;
  const double t = l2 > 0 ? std::clamp(((px - ax) * ex + (py - ay) * ey) / l2, 0.0, 1.0) : 0.0;
  return std::hypot(ax + t * ex - px, ay + t * ey - py);
}

// Distance from a floor point to a primitive's footprint (0 inside).
double footprintDistance(const Prim& p, double x, double y) {
  switch (p.kind) {
    case Prim::WallK: return pointSegDist(x, y, p.ax, p.ay, p.bx, p.by);
    case Prim::BoxK: {
      const double c = std::cos(p.yaw), s = std::sin(p.yaw);
      const double lx = c * (x - p.cx) + s * (y - p.cy), ly = -s * (x - p.cx) + c * (y - p.cy);
      return std::hypot(std::max(std::abs(lx) - p.hx, 0.0), std::max(std::abs(ly) - p.hy, 0.0));
    }
    case Prim::CylK: return std::max(std::hypot(x - p.cx, y - p.cy) - p.r, 0.0);
    case Prim::BallK: return std::hypot(x - p.cx, y - p.cy);  // touches the floor at one point
  }
  return 1e9;
}

}  // namespace

void Renderer::Impl::buildLightMap() {
  const Lighting& L = world.light;
  Eigen::Vector3d dir = L.direction;
  if (dir.norm() < 1e-9 || dir.z() >= 0) dir = {0, 0, -1};
  dir.normalize();
  const double nl = std::max(0.0, -dir.z());
  lightDefault = static_cast<float>(L.brightness * (L.ambient + L.diffuse * nl));
  if (!L.shadows || prims.empty()) return;
  // Extent: every primitive plus its shadow and a margin for contact darkening.
  const double horiz = std::hypot(dir.x(), dir.y());
  const double rise = horiz > 1e-9 ? -dir.z() / horiz : 1e9;  // height gained per horizontal metre toward the light
  const double sdx = horiz > 1e-9 ? dir.x() / horiz : 0, sdy = horiz > 1e-9 ? dir.y() / horiz : 0;
  const double margin = 0.25;
  auto bbox = [&](const Prim& p, double& x0, double& y0, double& x1, double& y1) {
    const double rr = p.kind == Prim::WallK ? 0 : (p.kind == Prim::BoxK ? std::hypot(p.hx, p.hy) : p.r);
    x0 = std::min(p.ax, p.bx), x1 = std::max(p.ax, p.bx), y0 = std::min(p.ay, p.by), y1 = std::max(p.ay, p.by);
    if (p.kind != Prim::WallK) x0 = p.cx - rr, x1 = p.cx + rr, y0 = p.cy - rr, y1 = p.cy + rr;
    const double len = horiz > 1e-9 ? std::min(p.height / rise, 20.0) : 0.0;
    const double ox = sdx * len, oy = sdy * len;
    x0 = std::min(x0, x0 + ox) - margin, x1 = std::max(x1, x1 + ox) + margin;
    y0 = std::min(y0, y0 + oy) - margin, y1 = std::max(y1, y1 + oy) + margin;
  };
  double X0 = 1e30, Y0 = 1e30, X1 = -1e30, Y1 = -1e30;
  for (const auto& p : prims) {
    double a, b, c, d;
    bbox(p, a, b, c, d);
    X0 = std::min(X0, a), Y0 = std::min(Y0, b), X1 = std::max(X1, c), Y1 = std::max(Y1, d);
  }
  cell = 0.01;
  while ((X1 - X0) * (Y1 - Y0) / (cell * cell) > 2e6) cell *= 1.25;  // bounded memory for large worlds
  const int gw = static_cast<int>(std::ceil((X1 - X0) / cell)) + 1, gh = static_cast<int>(std::ceil((Y1 - Y0) / cell)) + 1;
  lx0 = X0, ly0 = Y0;
  cv::Mat1f shadow(gh, gw, 0.f), ambient(gh, gw, 1.f);
  for (const auto& p : prims) {
    double a, b, c, d;
    bbox(p, a, b, c, d);
    const int i0 = std::max(0, static_cast<int>((a - X0) / cell)), i1 = std::min(gw - 1, static_cast<int>((c - X0) / cell));
    const int j0 = std::max(0, static_cast<int>((b - Y0) / cell)), j1 = std::min(gh - 1, static_cast<int>((d - Y0) / cell));
    const double aoRange = 0.05 + 0.05 * std::min(p.height, 0.5);
    const double aoStrength = 0.45 * std::min(1.0, p.height / 0.05);
    for (int j = j0; j <= j1; ++j) {
      float* sh = shadow[j];
      float* am = ambient[j];
      const double y = Y0 + j * cell;
      for (int i = i0; i <= i1; ++i) {
        const double x = X0 + i * cell;
        // Contact darkening: the floor near an object sees less of the sky.
        const double dist = footprintDistance(p, x, y);
        if (dist < 4 * aoRange) am[i] *= static_cast<float>(1.0 - aoStrength * std::exp(-dist / aoRange));
        if (sh[i] >= 1.f) continue;
        // Cast shadow: walk from the floor point toward the light.
        bool inShadow = false;
        if (p.kind == Prim::BallK) {
          const Eigen::Vector3d o(x - p.cx, y - p.cy, -p.r), v = -dir;
          const double bq = o.dot(v), cq = o.squaredNorm() - p.r * p.r, disc = bq * bq - cq;
          inShadow = disc >= 0 && -bq + std::sqrt(disc) > 0;  // the far intersection lies toward the light
        } else if (horiz <= 1e-9) {
          inShadow = footprintDistance(p, x, y) <= 0;
        } else {
          double tin, tout;
          if (footprintInterval(p, x, y, -sdx, -sdy, tin, tout) && tout >= 0)
            inShadow = std::max(tin, 0.0) * rise < p.height;
        }
        if (inShadow) sh[i] = 1.f;
      }
    }
  }
  const double sigma = std::max(L.softness_m, 0.0) / cell;
  if (sigma > 0.3) cv::GaussianBlur(shadow, shadow, cv::Size(0, 0), sigma);
  cv::GaussianBlur(ambient, ambient, cv::Size(0, 0), 1.0);
  flx0 = static_cast<float>(lx0), fly0 = static_cast<float>(ly0), invCell = static_cast<float>(1.0 / cell);
  light.create(gh, gw);
  const float amb = static_cast<float>(L.ambient), dif = static_cast<float>(L.diffuse * nl);
  const float gain = static_cast<float>(L.brightness);
  for (int j = 0; j < gh; ++j)
    for (int i = 0; i < gw; ++i) light(j, i) = gain * (amb * ambient(j, i) + dif * (1.f - shadow(j, i)) * (0.6f + 0.4f * ambient(j, i)));
}

float Renderer::Impl::floorLight(float x, float y) const {
  if (light.empty()) return lightDefault;
  const float gx = (x - flx0) * invCell, gy = (y - fly0) * invCell;
  if (!(gx >= 0 && gy >= 0 && gx < light.cols - 1 && gy < light.rows - 1)) return lightDefault;
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const float tx = gx - i, ty = gy - j;
  const float* r0 = light[j] + i;
  const float* r1 = light[j + 1] + i;
  const float top = r0[0] + (r0[1] - r0[0]) * tx, bot = r1[0] + (r1[1] - r1[0]) * tx;
  return top + (bot - top) * ty;
}

cv::Vec3f Renderer::Impl::floorTexture(float x, float y, float w) const {
  const Floor& f = world.floor;
  const float sc = static_cast<float>(f.scale_m), isc = invScale;
  switch (f.texture) {
    case FloorTexture::Plain: {
      // Faint large-scale mottling so that a plain floor is not perfectly uniform.
      const float m = valueNoise(x * 2.0f, y * 2.0f, 11) - 0.5f;
      return f.colour * (1.0f + 0.06f * m);
    }
    case FloorTexture::Tiles: {
      const float u = x * isc, v = y * isc, wu = w * isc;
      const float g = 0.035f;
      const float gx = filteredPulse(u + 0.5f * g, g, wu), gy = filteredPulse(v + 0.5f * g, g, wu);
      const float grout = 1 - (1 - gx) * (1 - gy);
      const float var = 1.0f + 0.08f * (hash01(ifloor(u),
                                                ifloor(v), 7) - 0.5f);
      const float fs = fade(w, 1.f / 120.f);
      const float speck = fs > 0 ? 0.08f * (valueNoise(x * 120.f, y * 120.f, 3) - 0.5f) * fs : 0.f;
      return mix(f.colour * (var + speck), f.colour2, grout);
    }
    case FloorTexture::Checker: {
      const float u = x * isc, v = y * isc, wu = w * isc;
      const float a = filteredPulse(u, 0.5f, wu), b = filteredPulse(v, 0.5f, wu);
      return mix(f.colour, f.colour2, a * (1 - b) + (1 - a) * b);
    }
    case FloorTexture::Carpet:
    case FloorTexture::Pattern: {
      const float csc = f.texture == FloorTexture::Carpet ? sc : 0.06f;
      const float icsc = f.texture == FloorTexture::Carpet ? isc : 1.0f / 0.06f;
      // Octaves that the pixel footprint averages away are skipped.
      float n = 0;
      if (const float f1 = fade(w, csc); f1 > 0) n += 0.45f * (valueNoise(x * icsc, y * icsc, 1) - 0.5f) * f1;
      if (const float f2 = fade(w, csc * 0.25f); f2 > 0)
        n += 0.30f * (valueNoise(x * 4 * icsc, y * 4 * icsc, 2) - 0.5f) * f2;
      if (const float f3 = fade(w, 1.f / 600.f); f3 > 0) n += 0.55f * (valueNoise(x * 600.f, y * 600.f, 5) - 0.5f) * f3;
      if (f.texture == FloorTexture::Carpet) return mix(f.colour, f.colour2, std::clamp(0.5f + 1.6f * n, 0.f, 1.f));
      const cv::Vec3f base = f.colour * (1.0f + 0.5f * n);
      // Diamond lattice lines and a dot in each diamond.
      const float a = (x + y) * isc, b = (x - y) * isc, wu = w * isc;
      const float g = 0.06f;
      const float la = filteredPulse(a + 0.5f * g, g, wu), lb = filteredPulse(b + 0.5f * g, g, wu);
      const float fa = a - ffloor(a) - 0.5f, fb = b - ffloor(b) - 0.5f;
      const float r = std::sqrt(fa * fa + fb * fb);
      const float dot = std::clamp((0.14f - r) / std::max(wu, 0.01f) + 0.5f, 0.f, 1.f);
      const float dotFaded = dot + (0.06f - dot) * std::clamp(wu * 3.f - 0.3f, 0.f, 1.f);
      const float motif = std::clamp(1 - (1 - la) * (1 - lb) + dotFaded, 0.f, 1.f);
      return mix(base, f.colour2 * (1.0f + 0.3f * n), motif);
    }
  }
  return f.colour;
}

Renderer::Renderer(const World& world, const CameraModel& camera) : impl_(std::make_unique<Impl>()) {
  impl_->world = world;
  impl_->cam = camera;
  impl_->invScale = static_cast<float>(1.0 / std::max(world.floor.scale_m, 1e-6));
  impl_->buildRays();
  impl_->buildPrims();
  impl_->buildLightMap();
  impl_->noiseTable = &gaussianNoiseTable();
  const float b = static_cast<float>(world.light.brightness);
  impl_->skyTop = cv::Vec3f(0.36f, 0.34f, 0.33f) * b;
  impl_->skyBottom = cv::Vec3f(0.26f, 0.25f, 0.25f) * b;
}

Renderer::~Renderer() = default;

void Renderer::render(const Pose2D& robotPose, RenderOutput& out, std::uint64_t noiseSeed) const {
  const Impl& m = *impl_;
  const int W = m.W, H = m.H;
  out.image.create(H, W);
  out.label.create(H, W);
  out.depth_m.create(H, W);
  out.objectId.create(H, W);

  const double ct = std::cos(robotPose.theta_rad), st = std::sin(robotPose.theta_rad);
  const double camX = robotPose.x_m + ct * m.cam.mount.x_m - st * m.cam.mount.y_m;
  const double camY = robotPose.y_m + st * m.cam.mount.x_m + ct * m.cam.mount.y_m;
  const float camH = m.camH;
  auto toLocal = [&](double x, double y, float& lx, float& ly) {
    const double dx = x - camX, dy = y - camY;
    lx = static_cast<float>(ct * dx + st * dy);
    ly = static_cast<float>(-st * dx + ct * dy);
  };

  // Move primitives into the camera-centred robot frame.
  std::vector<LocalPrim> lp;
  lp.reserve(m.prims.size());
  for (const Prim& p : m.prims) {
    LocalPrim l{};
    l.kind = p.kind;
    l.id = p.id;
    l.colour = p.colour;
    l.z0 = -camH;
    l.z1 = static_cast<float>(p.height) - camH;
    toLocal(p.sx, p.sy, l.bx, l.by);
    l.bz = static_cast<float>(p.sz) - camH;
    l.br = static_cast<float>(p.sr);
    switch (p.kind) {
      case Prim::WallK: {
        float bx, by;
        toLocal(p.ax, p.ay, l.p0, l.p1);
        toLocal(p.bx, p.by, bx, by);
        l.p2 = bx - l.p0, l.p3 = by - l.p1;
        break;
      }
      case Prim::BoxK: {
        const double yawRel = p.yaw - robotPose.theta_rad;
        const float c = static_cast<float>(std::cos(yawRel)), s = static_cast<float>(std::sin(yawRel));
        float cx, cy;
        toLocal(p.cx, p.cy, cx, cy);
        // Camera origin in the box frame.
        l.p0 = c * -cx + s * -cy;
        l.p1 = -s * -cx + c * -cy;
        l.p2 = c, l.p3 = s;
        l.p4 = static_cast<float>(p.hx), l.p5 = static_cast<float>(p.hy);
        break;
      }
      case Prim::CylK:
        toLocal(p.cx, p.cy, l.p0, l.p1);
        l.p2 = l.p0 * l.p0 + l.p1 * l.p1 - static_cast<float>(p.r * p.r);
        l.p5 = static_cast<float>(p.r);
        break;
      case Prim::BallK:
        toLocal(p.cx, p.cy, l.p0, l.p1);
        l.p4 = static_cast<float>(p.r) - camH;
        l.p5 = static_cast<float>(p.r);
        l.p2 = l.p0 * l.p0 + l.p1 * l.p1 + l.p4 * l.p4 - l.p5 * l.p5;
        break;
    }
    lp.push_back(l);
  }
  // Light direction in the robot frame, pointing toward the light.
  Eigen::Vector3d Ld = m.world.light.direction;
  if (Ld.norm() < 1e-9 || Ld.z() >= 0) Ld = {0, 0, -1};
  Ld.normalize();
  const float toLx = static_cast<float>(-(ct * Ld.x() + st * Ld.y()));
  const float toLy = static_cast<float>(-(-st * Ld.x() + ct * Ld.y()));
  const float toLz = static_cast<float>(-Ld.z());
  const float amb = static_cast<float>(m.world.light.ambient), dif = static_cast<float>(m.world.light.diffuse);
  const float gain = static_cast<float>(m.world.light.brightness);
  const float noiseScale = static_cast<float>(m.world.noiseSigma / kNoiseTableSigma);
  const std::uint64_t seedMix = splitmix64(noiseSeed * 0x9e3779b97f4a7c15ull + 12345);
  const float fct = static_cast<float>(ct), fst = static_cast<float>(st);
  const float fcamX = static_cast<float>(camX), fcamY = static_cast<float>(camY);

  std::vector<std::uint16_t> list;
  list.reserve(lp.size());
  for (int ty = 0; ty < m.tilesY; ++ty)
    for (int tx = 0; tx < m.tilesX; ++tx) {
      const TileCone& tc = m.tiles[static_cast<size_t>(ty) * m.tilesX + tx];
      list.clear();
      for (size_t k = 0; k < lp.size(); ++k) {
        const LocalPrim& l = lp[k];
        const float d2 = l.bx * l.bx + l.by * l.by + l.bz * l.bz;
        if (d2 <= l.br * l.br) {
          list.push_back(static_cast<std::uint16_t>(k));
          continue;
        }
        // Beyond the furthest floor point of the tile: every ray has met the floor first.
        if (std::sqrt(l.bx * l.bx + l.by * l.by) - l.br > tc.maxFloorH) continue;
        const float d = std::sqrt(d2);
        const float sinB = l.br / d, cosB = std::sqrt(1 - sinB * sinB);
        const float cosA = (tc.ax * l.bx + tc.ay * l.by + tc.az * l.bz) / d;
        // Inside the cone widened by the sphere's angular radius?
        // cos and sin of (half angle + beta); a negative sine means the sum exceeds 180 deg.
        const float cosSum = tc.cosH * cosB - tc.sinH * sinB;
        const float sinSum = tc.sinH * cosB + tc.cosH * sinB;
        if (sinSum < 0 || cosA >= cosSum) list.push_back(static_cast<std::uint16_t>(k));
      }
      const int u1 = std::min(W, (tx + 1) * kTile), v1 = std::min(H, (ty + 1) * kTile);
      const std::int8_t* rowNoise[kTile];
      for (int v = ty * kTile; v < v1; ++v)
        rowNoise[v - ty * kTile] =
            m.noiseTable->data() + (splitmix64(seedMix ^ static_cast<std::uint64_t>(v)) % (m.noiseTable->size() - 3 * W));
      for (int v = ty * kTile; v < v1; ++v) {
        cv::Vec3b* img = out.image[v];
        std::uint8_t* lab = out.label[v];
        float* dep = out.depth_m[v];
        std::uint16_t* oid = out.objectId[v];
        for (int u = tx * kTile; u < u1; ++u) {
          const size_t i = static_cast<size_t>(v) * W + u;
          const float rx = m.ux[i], ry = m.uy[i], rs = m.s[i], ris = m.invS[i];
          float best = m.hF[i];
          int hit = -1;
          int face = 0;  // 0 side, 1 top
          float nx = 0, ny = 0;
          for (std::uint16_t k : list) {
            const LocalPrim& l = lp[k];
            float tin, tout;
            float fnx = 0, fny = 0;
            if (l.kind == Prim::WallK) {
              const float den = rx * l.p3 - ry * l.p2;
              if (std::abs(den) < 1e-9f) continue;
              const float inv = 1.0f / den;
              const float t = (l.p0 * l.p3 - l.p1 * l.p2) * inv;
              const float f = (l.p0 * ry - l.p1 * rx) * inv;
              if (f < 0 || f > 1 || t <= 1e-4f || t >= best) continue;
              const float z = rs * t;
              if (z < l.z0 || z > l.z1) continue;
              best = t, hit = k, face = 0;
              // Wall normal facing the camera.
              const float len = std::sqrt(l.p2 * l.p2 + l.p3 * l.p3);
              nx = -l.p3 / len, ny = l.p2 / len;
              if (nx * rx + ny * ry > 0) nx = -nx, ny = -ny;
              continue;
            } else if (l.kind == Prim::BoxK) {
              const float dx = l.p2 * rx + l.p3 * ry, dy = -l.p3 * rx + l.p2 * ry;
              float tx0, tx1, ty0, ty1;
              if (std::abs(dx) < 1e-9f) {
                if (std::abs(l.p0) > l.p4) continue;
                tx0 = -kInf, tx1 = kInf;
              } else {
                const float id = 1.0f / dx;
                tx0 = (-l.p4 - l.p0) * id, tx1 = (l.p4 - l.p0) * id;
                if (tx0 > tx1) std::swap(tx0, tx1);
              }
              if (std::abs(dy) < 1e-9f) {
                if (std::abs(l.p1) > l.p5) continue;
                ty0 = -kInf, ty1 = kInf;
              } else {
                const float id = 1.0f / dy;
                ty0 = (-l.p5 - l.p1) * id, ty1 = (l.p5 - l.p1) * id;
                if (ty0 > ty1) std::swap(ty0, ty1);
              }
              tin = std::max(tx0, ty0), tout = std::min(tx1, ty1);
              if (tin > tout) continue;
              // Face normal in the box frame, rotated back to the robot frame.
              float bnx = 0, bny = 0;
              if (tx0 > ty0) bnx = dx > 0 ? -1.f : 1.f;
              else bny = dy > 0 ? -1.f : 1.f;
              fnx = l.p2 * bnx - l.p3 * bny, fny = l.p3 * bnx + l.p2 * bny;
            } else if (l.kind == Prim::CylK) {
              const float b = rx * l.p0 + ry * l.p1;
              const float disc = b * b - l.p2;
              if (disc < 0) continue;
              const float sq = std::sqrt(disc);
              tin = b - sq, tout = b + sq;
            } else {  // ball
              const float B = rx * l.p0 + ry * l.p1 + rs * l.p4;
              const float qq = m.q[i];
              const float disc = B * B - qq * l.p2;
              if (disc < 0) continue;
              const float t = (B - std::sqrt(disc)) / qq;
              if (t <= 1e-4f || t >= best) continue;
              best = t, hit = k, face = 2;
              continue;
            }
            // Vertical prism: clip the horizontal interval by the height range.
            float hz0 = l.z0 * ris, hz1 = l.z1 * ris;
            if (hz0 > hz1) std::swap(hz0, hz1);
            const float enter = std::max(tin, hz0), exit = std::min(tout, hz1);
            if (enter > exit || enter <= 1e-4f || enter >= best) continue;
            best = enter, hit = k;
            if (hz0 > tin) {
              face = 1;
            } else {
              face = 0;
              if (l.kind == Prim::CylK) {
                fnx = (rx * enter - l.p0) / l.p5, fny = (ry * enter - l.p1) / l.p5;
              }
              nx = fnx, ny = fny;
            }
          }

          cv::Vec3f c;
          if (hit < 0 && best < kInf) {  // floor
            const float lx = m.fpx[i], ly = m.fpy[i];
            const float wx = fcamX + fct * lx - fst * ly, wy = fcamY + fst * lx + fct * ly;
            c = m.floorTexture(wx, wy, m.fw[i]) * m.floorLight(wx, wy);
            lab[u] = 0;
            dep[u] = best * m.kd[i];
            oid[u] = 0;
          } else if (hit < 0) {  // nothing: a dim background
            const float t = std::clamp(static_cast<float>(v) / H * 2.f, 0.f, 1.f);
            c = mix(m.skyTop, m.skyBottom, t);
            lab[u] = 255;
            dep[u] = 0;
            oid[u] = 0;
          } else {
            const LocalPrim& l = lp[static_cast<size_t>(hit)];
            const float z = camH + rs * best;  // height of the hit above the floor
            float nz = 0;
            if (face == 1) {
              nx = ny = 0, nz = 1;
            } else if (face == 2) {
              nx = (rx * best - l.p0) / l.p5, ny = (ry * best - l.p1) / l.p5, nz = (rs * best - l.p4) / l.p5;
            }
            const float lam = std::max(0.f, nx * toLx + ny * toLy + nz * toLz);
            // Contact darkening at the base of an object.
            const float ao = face == 2 ? 1.f : 1.f - 0.35f * std::exp(-z * 30.f);
            // Faint surface grain (paint, cardboard) so that surfaces are not perfectly flat.
            const float hx = rx * best, hy = ry * best;
            const float wx = fcamX + fct * hx - fst * hy, wy = fcamY + fst * hx + fct * hy;
            const float grain = 1.0f + 0.06f * (valueNoise(wx * 25.f + wy * 13.f, z * 25.f + (wy - wx) * 8.f, 9) - 0.5f);
            c = l.colour * (gain * (amb * ao + dif * lam) * grain);
            lab[u] = 255;
            dep[u] = best * m.kd[i];
            oid[u] = l.id;
          }
          // Sensor noise: Gaussian samples from the table, read from a hashed
          // offset per row and frame.
          const std::int8_t* nz = rowNoise[v - ty * kTile] + 3 * u;
          const float vg = m.vig[i] * 255.f;
          cv::Vec3b& px = img[u];
          px[0] = static_cast<std::uint8_t>(std::clamp(c[0] * vg + nz[0] * noiseScale + 0.5f, 0.f, 255.f));
          px[1] = static_cast<std::uint8_t>(std::clamp(c[1] * vg + nz[1] * noiseScale + 0.5f, 0.f, 255.f));
          px[2] = static_cast<std::uint8_t>(std::clamp(c[2] * vg + nz[2] * noiseScale + 0.5f, 0.f, 255.f));
        }
      }
    }
}

}  // namespace sightline::sim
