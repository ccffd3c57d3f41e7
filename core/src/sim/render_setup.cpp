// Renderer set-up: per-pixel rays, world primitives, the floor light map, noise
// tables; and per frame the moving obstacles' primitives and shadow patches.
#include <opencv2/imgproc.hpp>

#include "sim/render_internal.hpp"

namespace sightline::sim {
namespace render {

// Lattice of random bytes for value noise (a table read is cheaper than a
// hash per lattice corner); 512 x 512, generated once from a fixed seed. Three
// bytes of padding follow, so that a 32-bit read at any lattice byte stays in
// the block (render_avx2.cpp's gathers).
const std::uint8_t* noiseLattice() {
  static const std::vector<std::uint8_t> table = [] {
    std::vector<std::uint8_t> t(kLattice * kLattice + 3, 0);
    for (int y = 0; y < kLattice; ++y)
      for (int x = 0; x < kLattice; ++x) t[static_cast<size_t>(y) * kLattice + x] = static_cast<std::uint8_t>(hash3(x, y, 99) >> 24);
    return t;
  }();
  return table.data();
}

const std::uint8_t* const kLat = noiseLattice();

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

static double pointSegDist(double px, double py, double ax, double ay, double bx, double by) {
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


LightGeom::LightGeom(const Lighting& L) {
  dir = L.direction;
  if (dir.norm() < 1e-9 || dir.z() >= 0) dir = {0, 0, -1};
  dir.normalize();
  horiz = std::hypot(dir.x(), dir.y());
  rise = horiz > 1e-9 ? -dir.z() / horiz : 1e9;
  sdx = horiz > 1e-9 ? dir.x() / horiz : 0, sdy = horiz > 1e-9 ? dir.y() / horiz : 0;
}

float ShadePatch::at(float x, float y) const {
  const float gx = (x - x0) * invCell, gy = (y - y0) * invCell;
  if (!(gx >= 0 && gy >= 0 && gx < factor.cols - 1 && gy < factor.rows - 1)) return 1.f;
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const float tx = gx - i, ty = gy - j;
  const float* r0 = factor[j] + i;
  const float* r1 = factor[j + 1] + i;
  const float top = r0[0] + (r0[1] - r0[0]) * tx, bot = r1[0] + (r1[1] - r1[0]) * tx;
  return top + (bot - top) * ty;
}

namespace {

constexpr double kLightMargin_m = 0.25;

// Floor extent of a primitive, its shadow and a margin for contact darkening.
void shadeBounds(const Prim& p, const LightGeom& g, double& x0, double& y0, double& x1, double& y1) {
  const double rr = p.kind == Prim::WallK ? 0 : (p.kind == Prim::BoxK ? std::hypot(p.hx, p.hy) : p.r);
  x0 = std::min(p.ax, p.bx), x1 = std::max(p.ax, p.bx), y0 = std::min(p.ay, p.by), y1 = std::max(p.ay, p.by);
  if (p.kind != Prim::WallK) x0 = p.cx - rr, x1 = p.cx + rr, y0 = p.cy - rr, y1 = p.cy + rr;
  const double len = g.horiz > 1e-9 ? std::min(p.height / g.rise, 20.0) : 0.0;
  const double ox = g.sdx * len, oy = g.sdy * len;
  x0 = std::min(x0, x0 + ox) - kLightMargin_m, x1 = std::max(x1, x1 + ox) + kLightMargin_m;
  y0 = std::min(y0, y0 + oy) - kLightMargin_m, y1 = std::max(y1, y1 + oy) + kLightMargin_m;
}

// Marks a primitive's cast shadow (1) and multiplies in its contact darkening
// on a floor grid with corner (X0, Y0) and `cell` spacing.
void rasterisePrim(const Prim& p, const LightGeom& g, double X0, double Y0, double cell, cv::Mat1f& shadow,
                   cv::Mat1f& ambient) {
  const int gw = shadow.cols, gh = shadow.rows;
  double a, b, c, d;
  shadeBounds(p, g, a, b, c, d);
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
        const Eigen::Vector3d o(x - p.cx, y - p.cy, -p.r), v = -g.dir;
        const double bq = o.dot(v), cq = o.squaredNorm() - p.r * p.r, disc = bq * bq - cq;
        inShadow = disc >= 0 && -bq + std::sqrt(disc) > 0;  // the far intersection lies toward the light
      } else if (g.horiz <= 1e-9) {
        inShadow = footprintDistance(p, x, y) <= 0;
      } else {
        double tin, tout;
        if (footprintInterval(p, x, y, -g.sdx, -g.sdy, tin, tout) && tout >= 0)
          inShadow = std::max(tin, 0.0) * g.rise < p.height;
      }
      if (inShadow) sh[i] = 1.f;
    }
  }
}

}  // namespace
}  // namespace render

using render::Prim;

void Renderer::Impl::buildRays() {
  W = cam.width;
  H = cam.height;
  const size_t n = static_cast<size_t>(W) * H;
  for (auto* v : {&ux, &uy, &s, &invS, &q, &kd, &hF, &fpx, &fpy, &fw, &vig}) v->assign(n, 0.f);
  camH = static_cast<float>(cam.mount.height_m);
  using render::kInf;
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
  buildTiles(ray3);
  buildGroups();
}

void Renderer::Impl::buildTiles(const std::vector<Eigen::Vector3f>& ray3) {
  using render::kTile;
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

// A group's cone: around the mean of its tiles' axes, wide enough to hold each
// tile's cone (angle between the axes + the tile's half angle) with a margin
// far above float rounding, so that culling by group first never drops an
// object that a tile's own test would keep.
void Renderer::Impl::buildGroups() {
  using render::kGroup;
  groupsX = (tilesX + kGroup - 1) / kGroup;
  groupsY = (tilesY + kGroup - 1) / kGroup;
  groups.assign(static_cast<size_t>(groupsX) * groupsY, {});
  for (int gy = 0; gy < groupsY; ++gy)
    for (int gx = 0; gx < groupsX; ++gx) {
      const int tx1 = std::min(tilesX, (gx + 1) * kGroup), ty1 = std::min(tilesY, (gy + 1) * kGroup);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      float maxH = 0;
      for (int ty = gy * kGroup; ty < ty1; ++ty)
        for (int tx = gx * kGroup; tx < tx1; ++tx) {
          const render::TileCone& t = tiles[static_cast<size_t>(ty) * tilesX + tx];
          sum += Eigen::Vector3d(t.ax, t.ay, t.az);
          maxH = std::max(maxH, t.maxFloorH);
        }
      const Eigen::Vector3d a = sum.normalized();
      double half = 0;
      for (int ty = gy * kGroup; ty < ty1; ++ty)
        for (int tx = gx * kGroup; tx < tx1; ++tx) {
          const render::TileCone& t = tiles[static_cast<size_t>(ty) * tilesX + tx];
          const Eigen::Vector3d ta = Eigen::Vector3d(t.ax, t.ay, t.az).normalized();
          const double between = std::acos(std::clamp(a.dot(ta), -1.0, 1.0));
          half = std::max(half, between + std::atan2(static_cast<double>(t.sinH), static_cast<double>(t.cosH)));
        }
      half = std::min(half + 5e-3, M_PI);
      groups[static_cast<size_t>(gy) * groupsX + gx] = {static_cast<float>(a.x()), static_cast<float>(a.y()),
                                                        static_cast<float>(a.z()), static_cast<float>(std::cos(half)),
                                                        static_cast<float>(std::sin(half)), maxH};
    }
}

namespace {

Prim boxPrim(std::uint16_t id, const cv::Vec3f& colour, const Eigen::Vector2d& c, double sx_m, double sy_m,
             double sz_m, double yaw_rad) {
  Prim p{};
  p.kind = Prim::BoxK;
  p.id = id;
  p.colour = colour;
  p.cx = c.x(), p.cy = c.y(), p.hx = 0.5 * sx_m, p.hy = 0.5 * sy_m;
  p.yaw = yaw_rad, p.height = sz_m;
  p.sx = p.cx, p.sy = p.cy, p.sz = 0.5 * sz_m;
  p.sr = 0.5 * std::sqrt(sx_m * sx_m + sy_m * sy_m + sz_m * sz_m);
  return p;
}

Prim cylinderPrim(std::uint16_t id, const cv::Vec3f& colour, const Eigen::Vector2d& c, double r, double h) {
  Prim p{};
  p.kind = Prim::CylK;
  p.id = id;
  p.colour = colour;
  p.cx = c.x(), p.cy = c.y(), p.r = r, p.height = h;
  p.sx = p.cx, p.sy = p.cy, p.sz = 0.5 * h;
  p.sr = std::hypot(r, 0.5 * h);
  return p;
}

Prim ballPrim(std::uint16_t id, const cv::Vec3f& colour, const Eigen::Vector2d& c, double r) {
  Prim p{};
  p.kind = Prim::BallK;
  p.id = id;
  p.colour = colour;
  p.cx = c.x(), p.cy = c.y(), p.r = r, p.height = 2 * r;
  p.sx = p.cx, p.sy = p.cy, p.sz = r, p.sr = r;
  return p;
}

}  // namespace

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
  for (const auto& b : world.boxes) prims.push_back(boxPrim(id++, b.colour, b.centre, b.sx_m, b.sy_m, b.sz_m, b.yaw_rad));
  for (const auto& c : world.cylinders) prims.push_back(cylinderPrim(id++, c.colour, c.centre, c.radius_m, c.height_m));
  for (const auto& b : world.balls) prims.push_back(ballPrim(id++, b.colour, b.centre, b.radius_m));
  firstMoverId = id;
  moverStart = MovingObstacles(world).poses();
}

std::vector<Prim> Renderer::Impl::moverPrims(const std::vector<MoverPose>& poses) const {
  std::vector<Prim> out;
  for (std::size_t i = 0; i < world.movers.size() && i < poses.size(); ++i) {
    const Mover& m = world.movers[i];
    const auto id = static_cast<std::uint16_t>(firstMoverId + i);
    for (const MoverPart& part : moverParts(m, poses[i])) {
      if (part.kind == MoverShape::Box)
        out.push_back(boxPrim(id, m.colour, part.centre, 2 * part.hx_m, 2 * part.hy_m, part.height_m, part.yaw_rad));
      else if (part.kind == MoverShape::Ball)
        out.push_back(ballPrim(id, m.colour, part.centre, part.radius_m));
      else
        out.push_back(cylinderPrim(id, m.colour, part.centre, part.radius_m, part.height_m));
    }
  }
  return out;
}

void Renderer::Impl::buildLightMap() {
  const Lighting& L = world.light;
  const render::LightGeom g(L);
  const double nl = std::max(0.0, -g.dir.z());
  lightDefault = static_cast<float>(L.brightness * (L.ambient + L.diffuse * nl));
  if (!L.shadows || prims.empty()) return;
  double X0 = 1e30, Y0 = 1e30, X1 = -1e30, Y1 = -1e30;
  for (const auto& p : prims) {
    double a, b, c, d;
    render::shadeBounds(p, g, a, b, c, d);
    X0 = std::min(X0, a), Y0 = std::min(Y0, b), X1 = std::max(X1, c), Y1 = std::max(Y1, d);
  }
  cell = 0.01;
  while ((X1 - X0) * (Y1 - Y0) / (cell * cell) > 2e6) cell *= 1.25;  // bounded memory for large worlds
  const int gw = static_cast<int>(std::ceil((X1 - X0) / cell)) + 1, gh = static_cast<int>(std::ceil((Y1 - Y0) / cell)) + 1;
  lx0 = X0, ly0 = Y0;
  cv::Mat1f shadow(gh, gw, 0.f), ambient(gh, gw, 1.f);
  for (const auto& p : prims) render::rasterisePrim(p, g, X0, Y0, cell, shadow, ambient);
  const double sigma = std::max(L.softness_m, 0.0) / cell;
  if (sigma > 0.3) cv::GaussianBlur(shadow, shadow, cv::Size(0, 0), sigma);
  cv::GaussianBlur(ambient, ambient, cv::Size(0, 0), 1.0);
  flx0 = static_cast<float>(lx0), fly0 = static_cast<float>(ly0), invCell = static_cast<float>(1.0 / cell);
  light.create(gh, gw);
  const float amb = static_cast<float>(L.ambient), dif = static_cast<float>(L.diffuse * nl);
  const float gain = static_cast<float>(L.brightness);
  for (int j = 0; j < gh; ++j)
    for (int i = 0; i < gw; ++i) light(j, i) = gain * (amb * ambient(j, i) + dif * (1.f - shadow(j, i)) * (0.6f + 0.4f * ambient(j, i)));
  lightData = light[0];
  lightStride = light.step1();
  lightMaxGx = static_cast<float>(light.cols - 1), lightMaxGy = static_cast<float>(light.rows - 1);
}

// As the static light map, on a coarser grid around each mover, expressed as a
// factor on the unoccluded light (amb + dif): overlapping a static shadow, the
// two darkenings multiply.
std::vector<render::ShadePatch> Renderer::Impl::moverShade(const std::vector<Prim>& moverPrims) const {
  std::vector<render::ShadePatch> out;
  const Lighting& L = world.light;
  if (!L.shadows || moverPrims.empty()) return out;
  const render::LightGeom g(L);
  const double nl = std::max(0.0, -g.dir.z());
  const float amb = static_cast<float>(L.ambient), dif = static_cast<float>(L.diffuse * nl);
  if (amb + dif <= 0) return out;
  constexpr double kCell = 0.02;
  for (std::size_t k = 0; k < moverPrims.size();) {
    std::size_t e = k;  // the parts of one mover share its id
    double X0 = 1e30, Y0 = 1e30, X1 = -1e30, Y1 = -1e30;
    for (; e < moverPrims.size() && moverPrims[e].id == moverPrims[k].id; ++e) {
      double a, b, c, d;
      render::shadeBounds(moverPrims[e], g, a, b, c, d);
      X0 = std::min(X0, a), Y0 = std::min(Y0, b), X1 = std::max(X1, c), Y1 = std::max(Y1, d);
    }
    const int gw = static_cast<int>(std::ceil((X1 - X0) / kCell)) + 1, gh = static_cast<int>(std::ceil((Y1 - Y0) / kCell)) + 1;
    cv::Mat1f shadow(gh, gw, 0.f), ambient(gh, gw, 1.f);
    for (std::size_t i = k; i < e; ++i) render::rasterisePrim(moverPrims[i], g, X0, Y0, kCell, shadow, ambient);
    const double sigma = std::max(L.softness_m, 0.0) / kCell;
    if (sigma > 0.3) cv::GaussianBlur(shadow, shadow, cv::Size(0, 0), sigma);
    cv::GaussianBlur(ambient, ambient, cv::Size(0, 0), 0.5);
    render::ShadePatch patch;
    patch.x0 = static_cast<float>(X0), patch.y0 = static_cast<float>(Y0), patch.invCell = static_cast<float>(1.0 / kCell);
    patch.factor.create(gh, gw);
    for (int j = 0; j < gh; ++j)
      for (int i = 0; i < gw; ++i)
        patch.factor(j, i) = (amb * ambient(j, i) + dif * (1.f - shadow(j, i)) * (0.6f + 0.4f * ambient(j, i))) / (amb + dif);
    out.push_back(std::move(patch));
    k = e;
  }
  return out;
}

}  // namespace sightline::sim
