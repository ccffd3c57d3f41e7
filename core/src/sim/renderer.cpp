// Ray-casting renderer.
//
// Speed (>= 30 frames/s at 640x480 on one core) comes from:
//  - per-pixel rays precomputed once in the robot frame (the camera is fixed on
//    the robot), so a frame only moves the few objects into the robot frame;
//  - walls, boxes and cylinders are vertical prisms: the ray's horizontal
//    projection is intersected in 2-D, then the hit height is checked;
//  - per 16x16 tile, a bounding cone of its rays culls objects outside the
//    view, and the tile's furthest floor point culls objects behind the floor
//    (first per group of 4x4 tiles, with each sphere's terms made once a frame);
//  - the floor texture is a template parameter (no switch per pixel), and a tile
//    without objects takes a path with no ray at all;
//  - floor shadows and contact darkening are baked once into a floor light map
//    (moving obstacles get small per-frame patches);
//  - hash-based value noise for textures and sensor noise, floats per pixel,
//    no allocation per pixel.
// Set-up (rays, primitives, light maps, noise tables) is in render_setup.cpp.
#include "sightline/sim/renderer.hpp"

#include "sim/render_avx2.hpp"
#include "sim/render_floor.hpp"
#include "sim/render_trace.hpp"

#include <stdexcept>

namespace sightline::sim {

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

namespace {

// A primitive's bounding sphere, with what the cone test needs computed once
// per frame (the same float operations as the per-tile test always did).
struct CullSphere {
  float bx, by, bz;
  bool inside;      // the camera is inside the sphere: never culled
  float horizGap;   // horizontal distance to the sphere's near side
  float d, sinB, cosB;
};

// What one frame needs besides the renderer's fixed tables.
struct FrameCtx {
  double ct, st, camX, camY;
  float camH;
  float fct, fst, fcamX, fcamY;
  float toLx, toLy, toLz, amb, dif, gain, noiseScale;
  std::uint64_t seedMix;
  std::vector<LocalPrim> lp;
  std::vector<CullSphere> spheres;  // lp's bounding spheres
  std::vector<float> nearH;         // their horizontal distances (trace())
  cv::Mat3f* radiance = nullptr;    // renderRadiance(): colour x vignetting x 255 instead of bytes
  std::vector<ShadePatch> shade;  // moving obstacles' shadows
  bool avx2 = false;              // the floor eight pixels at a time (render_avx2.cpp)

  void toLocal(double x, double y, float& lx, float& ly) const {
    const double dx = x - camX, dy = y - camY;
    lx = static_cast<float>(ct * dx + st * dy);
    ly = static_cast<float>(-st * dx + ct * dy);
  }
};

// A primitive moved into the camera-centred robot frame.
LocalPrim toLocalPrim(const Prim& p, const FrameCtx& f, double robotTheta) {
  LocalPrim l{};
  l.kind = p.kind;
  l.id = p.id;
  l.colour = p.colour;
  l.z0 = -f.camH;
  l.z1 = static_cast<float>(p.height) - f.camH;
  f.toLocal(p.sx, p.sy, l.bx, l.by);
  l.bz = static_cast<float>(p.sz) - f.camH;
  l.br = static_cast<float>(p.sr);
  switch (p.kind) {
    case Prim::WallK: {
      float bx, by;
      f.toLocal(p.ax, p.ay, l.p0, l.p1);
      f.toLocal(p.bx, p.by, bx, by);
      l.p2 = bx - l.p0, l.p3 = by - l.p1;
      break;
    }
    case Prim::BoxK: {
      const double yawRel = p.yaw - robotTheta;
      const float c = static_cast<float>(std::cos(yawRel)), s = static_cast<float>(std::sin(yawRel));
      float cx, cy;
      f.toLocal(p.cx, p.cy, cx, cy);
      // Camera origin in the box frame.
      l.p0 = c * -cx + s * -cy;
      l.p1 = -s * -cx + c * -cy;
      l.p2 = c, l.p3 = s;
      l.p4 = static_cast<float>(p.hx), l.p5 = static_cast<float>(p.hy);
      break;
    }
    case Prim::CylK:
      f.toLocal(p.cx, p.cy, l.p0, l.p1);
      l.p2 = l.p0 * l.p0 + l.p1 * l.p1 - static_cast<float>(p.r * p.r);
      l.p5 = static_cast<float>(p.r);
      break;
    case Prim::BallK:
      f.toLocal(p.cx, p.cy, l.p0, l.p1);
      l.p4 = static_cast<float>(p.r) - f.camH;
      l.p5 = static_cast<float>(p.r);
      l.p2 = l.p0 * l.p0 + l.p1 * l.p1 + l.p4 * l.p4 - l.p5 * l.p5;
      break;
  }
  return l;
}

CullSphere cullSphere(const LocalPrim& l) {
  CullSphere c{};
  c.bx = l.bx, c.by = l.by, c.bz = l.bz;
  const float d2 = l.bx * l.bx + l.by * l.by + l.bz * l.bz;
  c.inside = d2 <= l.br * l.br;
  if (c.inside) return c;
  c.horizGap = std::sqrt(l.bx * l.bx + l.by * l.by) - l.br;
  c.d = std::sqrt(d2);
  c.sinB = l.br / c.d, c.cosB = std::sqrt(1 - c.sinB * c.sinB);
  return c;
}

// May the bounding sphere meet a ray of the cone?
inline bool mayMeet(const TileCone& tc, const CullSphere& c) {
  if (c.inside) return true;
  // Beyond the furthest floor point of the tile: every ray has met the floor first.
  if (c.horizGap > tc.maxFloorH) return false;
  const float cosA = (tc.ax * c.bx + tc.ay * c.by + tc.az * c.bz) / c.d;
  // Inside the cone widened by the sphere's angular radius?
  // cos and sin of (half angle + beta); a negative sine means the sum exceeds 180 deg.
  const float cosSum = tc.cosH * c.cosB - tc.sinH * c.sinB;
  const float sinSum = tc.sinH * c.cosB + tc.cosH * c.sinB;
  return sinSum < 0 || cosA >= cosSum;
}

// The primitives of `candidates` (in order) whose bounding sphere may meet a ray of the cone.
void cullCone(const TileCone& tc, const std::vector<CullSphere>& spheres, const std::vector<std::uint16_t>& candidates,
              std::vector<std::uint16_t>& list) {
  list.clear();
  for (const std::uint16_t k : candidates)
    if (mayMeet(tc, spheres[k])) list.push_back(k);
}


// Colour and ground truth of one pixel from its hit. Holds copies of the
// frame's scalars: the image stores (bytes) may alias anything reached through
// a reference, which would force a reload of each per pixel.
struct PixelShader {
  struct Scalars {
    float fcamX, fcamY, fct, fst, camH, toLx, toLy, toLz, amb, dif, gain;
  };
  const Renderer::Impl& m;
  const LocalPrim* lp;
  const ShadePatch *shadeBegin, *shadeEnd;
  Scalars f;

  PixelShader(const Renderer::Impl& impl, const FrameCtx& c)
      : m(impl), lp(c.lp.data()), shadeBegin(c.shade.data()), shadeEnd(c.shade.data() + c.shade.size()),
        f{c.fcamX, c.fcamY, c.fct, c.fst, c.camH, c.toLx, c.toLy, c.toLz, c.amb, c.dif, c.gain} {}

  template <FloorTexture T>
  SL_HOT_INLINE cv::Vec3f shade(const Ray& r, const Hit& h, size_t i, int v, std::uint8_t& lab, float& dep,
                                std::uint16_t& oid) const {
    if (h.prim < 0 && h.best < kInf) {  // floor
      const float lx = m.fpx[i], ly = m.fpy[i];
      const float wx = f.fcamX + f.fct * lx - f.fst * ly, wy = f.fcamY + f.fst * lx + f.fct * ly;
      float light = m.floorLight(wx, wy);
      if (shadeBegin != shadeEnd)
        for (const ShadePatch* p = shadeBegin; p != shadeEnd; ++p) light *= p->at(wx, wy);
      lab = 0, dep = h.best * m.kd[i], oid = 0;
      return m.floorTexture<T>(wx, wy, m.fw[i]) * light;
    }
    if (h.prim < 0) {  // nothing: a dim background
      const float t = std::clamp(static_cast<float>(v) / m.H * 2.f, 0.f, 1.f);
      lab = 255, dep = 0, oid = 0;
      return mix(m.skyTop, m.skyBottom, t);
    }
    const LocalPrim& l = lp[h.prim];
    const float best = h.best;
    const float z = f.camH + r.rs * best;  // height of the hit above the floor
    float nx = h.nx, ny = h.ny, nz = 0;
    if (h.face == 1) {
      nx = ny = 0, nz = 1;
    } else if (h.face == 2) {
      nx = (r.rx * best - l.p0) / l.p5, ny = (r.ry * best - l.p1) / l.p5, nz = (r.rs * best - l.p4) / l.p5;
    }
    const float lam = std::max(0.f, nx * f.toLx + ny * f.toLy + nz * f.toLz);
    // Contact darkening at the base of an object.
    const float ao = h.face == 2 ? 1.f : 1.f - 0.35f * std::exp(-z * 30.f);
    // Faint surface grain (paint, cardboard) so that surfaces are not perfectly flat.
    const float hx = r.rx * best, hy = r.ry * best;
    const float wx = f.fcamX + f.fct * hx - f.fst * hy, wy = f.fcamY + f.fst * hx + f.fct * hy;
    const float grain = 1.0f + 0.06f * (valueNoise(wx * 25.f + wy * 13.f, z * 25.f + (wy - wx) * 8.f, 9) - 0.5f);
    lab = 255, dep = best * m.kd[i], oid = l.id;
    return l.colour * (f.gain * (f.amb * ao + f.dif * lam) * grain);
  }

  // The floor pixels `idx` (indices into the per-pixel tables) four at a time,
  // each exactly as shade() colours it, into col[3 slot[k] ..] (interleaved).
  template <FloorTexture T>
  SL_HOT_INLINE void floor4(const int* idx, const int* slot, int n, float* col) const {
    for (int k0 = 0; k0 < n; k0 += 4) {
      // Four neighbours (the usual case) load at once; otherwise gather (the
      // last chunk repeats its last pixel).
      const bool run = k0 + 3 < n && idx[k0 + 3] == idx[k0] + 3 && slot[k0 + 3] == slot[k0] + 3;
      F4 lx, ly, w;
      if (run) {
        lx = F4::load(&m.fpx[idx[k0]]), ly = F4::load(&m.fpy[idx[k0]]), w = F4::load(&m.fw[idx[k0]]);
      } else {
        int ii[4];
        for (int k = 0; k < 4; ++k) ii[k] = idx[std::min(k0 + k, n - 1)];
        lx = F4::set(m.fpx[ii[0]], m.fpx[ii[1]], m.fpx[ii[2]], m.fpx[ii[3]]);
        ly = F4::set(m.fpy[ii[0]], m.fpy[ii[1]], m.fpy[ii[2]], m.fpy[ii[3]]);
        w = F4::set(m.fw[ii[0]], m.fw[ii[1]], m.fw[ii[2]], m.fw[ii[3]]);
      }
      const F4 wx = F4::splat(f.fcamX) + F4::splat(f.fct) * lx - F4::splat(f.fst) * ly;
      const F4 wy = F4::splat(f.fcamY) + F4::splat(f.fst) * lx + F4::splat(f.fct) * ly;
      F4 light4 = floorLight4(m, wx, wy);
      if (shadeBegin != shadeEnd) {  // moving obstacles' shadows: per lane
        float ax[4], ay[4], light[4];
        wx.store(ax), wy.store(ay), light4.store(light);
        for (int k = 0; k < 4; ++k)
          for (const ShadePatch* p = shadeBegin; p != shadeEnd; ++p) light[k] *= p->at(ax[k], ay[k]);
        light4 = F4::load(light);
      }
      const lanes4::CV c = lanes4::floorTextureV<T>(m.world.floor, m.invScale, wx, wy, w) * light4;
      float c0[4], c1[4], c2[4];
      c.c[0].store(c0), c.c[1].store(c1), c.c[2].store(c2);
      if (run) {
        float* out = col + 3 * slot[k0];
        for (int k = 0; k < 4; ++k) out[3 * k] = c0[k], out[3 * k + 1] = c1[k], out[3 * k + 2] = c2[k];
      } else {
        for (int k = 0; k < 4 && k0 + k < n; ++k) {
          float* out = col + 3 * slot[k0 + k];
          out[0] = c0[k], out[1] = c1[k], out[2] = c2[k];
        }
      }
    }
  }
};

FrameCtx frameContext(const Renderer::Impl& m, const Pose2D& pose, std::uint64_t noiseSeed,
                      const std::vector<MoverPose>& movers) {
  FrameCtx f;
  f.ct = std::cos(pose.theta_rad), f.st = std::sin(pose.theta_rad);
  f.camX = pose.x_m + f.ct * m.cam.mount.x_m - f.st * m.cam.mount.y_m;
  f.camY = pose.y_m + f.st * m.cam.mount.x_m + f.ct * m.cam.mount.y_m;
  f.camH = m.camH;
  const std::vector<Prim> moving = m.moverPrims(movers.empty() ? m.moverStart : movers);
  f.lp.reserve(m.prims.size() + moving.size());
  for (const Prim& p : m.prims) f.lp.push_back(toLocalPrim(p, f, pose.theta_rad));
  for (const Prim& p : moving) f.lp.push_back(toLocalPrim(p, f, pose.theta_rad));
  f.spheres.reserve(f.lp.size());
  for (const LocalPrim& l : f.lp) f.spheres.push_back(cullSphere(l));
  for (const CullSphere& c : f.spheres) f.nearH.push_back(c.inside ? -kInf : c.horizGap);
  f.shade = m.moverShade(moving);
  // Light direction in the robot frame, pointing toward the light.
  Eigen::Vector3d Ld = m.world.light.direction;
  if (Ld.norm() < 1e-9 || Ld.z() >= 0) Ld = {0, 0, -1};
  Ld.normalize();
  f.toLx = static_cast<float>(-(f.ct * Ld.x() + f.st * Ld.y()));
  f.toLy = static_cast<float>(-(-f.st * Ld.x() + f.ct * Ld.y()));
  f.toLz = static_cast<float>(-Ld.z());
  f.amb = static_cast<float>(m.world.light.ambient), f.dif = static_cast<float>(m.world.light.diffuse);
  f.gain = static_cast<float>(m.world.light.brightness);
  f.noiseScale = static_cast<float>(m.world.noiseSigma / kNoiseTableSigma);
  f.seedMix = splitmix64(noiseSeed * 0x9e3779b97f4a7c15ull + 12345);
  f.fct = static_cast<float>(f.ct), f.fst = static_cast<float>(f.st);
  f.fcamX = static_cast<float>(f.camX), f.fcamY = static_cast<float>(f.camY);
  // The AVX2 path's gathers index the light map with 32-bit offsets.
  f.avx2 = !m.scalarReference && rendererAvx2() && m.light.total() < (std::size_t{1} << 30);
  return f;
}

// One tile; without objects in its list a pixel is floor or background and
// needs no ray.
template <FloorTexture T, bool kObjects, bool kTruth>
void renderTile(const Renderer::Impl& m, const FrameCtx& f, int tx, int ty, const std::vector<std::uint16_t>& list,
                RenderOutput& out) {
  const int W = m.W;
  const int u1 = std::min(W, (tx + 1) * kTile), v1 = std::min(m.H, (ty + 1) * kTile);
  const PixelShader shader(m, f);
  const std::uint16_t* ids = list.data();
  const std::size_t nIds = list.size();
  const LocalPrim* lp = f.lp.data();
  const float* nearH = f.nearH.data();
  const float noiseScale = f.noiseScale;
  const bool lanes = !m.scalarReference;
  const FloorScalars floorS{f.fcamX, f.fcamY, f.fct, f.fst, f.shade.data(), f.shade.data() + f.shade.size()};
  const ObjectScalars objS{f.fcamX, f.fcamY, f.fct, f.fst, f.camH, f.toLx, f.toLy, f.toLz, f.amb, f.dif, f.gain};
  for (int v = ty * kTile; v < v1; ++v) {
    // Sensor noise: Gaussian samples from the table, read from a hashed offset per row and frame.
    const std::int8_t* rowNoise =
        m.noiseTable->data() + (splitmix64(f.seedMix ^ static_cast<std::uint64_t>(v)) % (m.noiseTable->size() - 3 * W));
    cv::Vec3b* img = out.image[v];
    // Without ground truth, its values go to a scratch row.
    std::uint8_t labRow[kTile];
    float depRow[kTile];
    std::uint16_t oidRow[kTile];
    const int u0 = tx * kTile;
    std::uint8_t* lab = labRow;
    float* dep = depRow;
    std::uint16_t* oid = oidRow;
    if constexpr (kTruth) lab = out.label[v] + u0, dep = out.depth_m[v] + u0, oid = out.objectId[v] + u0;
    // Shade the row into `col`: objects and background per pixel, the floor
    // (most of the image) four pixels at a time unless the reference is asked for.
    alignas(16) float col[3 * kTile];  // the row's colours, interleaved; each pixel is written below
    int floorIdx[kTile], floorSlot[kTile], nFloor = 0;
    Hit rowHits[kTile], objHits[kTile];  // rays traced eight at a time; the objects' hits
    int nTraced = 0, objIdx[kTile], objSlot[kTile], nObj = 0;
    if constexpr (kObjects)
      if (f.avx2)
        for (; u0 + nTraced + 8 <= u1; nTraced += 8)
          traceAvx2(m, static_cast<size_t>(v) * W + u0 + nTraced, ids, nIds, lp, nearH, rowHits + nTraced);
    for (int u = u0; u < u1; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      const int j = u - u0;
      Hit h;
      if constexpr (kObjects) {
        h = j < nTraced ? rowHits[j] : trace(Ray{m.ux[i], m.uy[i], m.s[i], m.invS[i], &m.q[i]}, m.hF[i], ids, nIds, lp, nearH);
      } else {
        h.best = m.hF[i];
      }
      if (lanes && h.prim < 0 && h.best < kInf) {
        floorIdx[nFloor] = static_cast<int>(i), floorSlot[nFloor++] = j;
        if constexpr (kTruth) lab[j] = 0, dep[j] = h.best * m.kd[i], oid[j] = 0;  // without: nobody reads them
      } else if (kObjects && f.avx2 && h.prim >= 0) {  // shaded eight at a time below
        objIdx[nObj] = static_cast<int>(i), objSlot[nObj] = j, objHits[nObj++] = h;
        if constexpr (kTruth) lab[j] = 255, dep[j] = h.best * m.kd[i], oid[j] = lp[h.prim].id;
      } else {
        // The ray is read only for an object's hit.
        const Ray r = kObjects ? Ray{m.ux[i], m.uy[i], m.s[i], m.invS[i], &m.q[i]} : Ray{};
        const cv::Vec3f c = shader.shade<T>(r, h, i, v, lab[j], dep[j], oid[j]);
        col[3 * j] = c[0], col[3 * j + 1] = c[1], col[3 * j + 2] = c[2];
      }
    }
    if (nObj > 0) objectsAvx2(m, objS, lp, objHits, objIdx, objSlot, nObj, col);
    if (nFloor > 0) {
      if (f.avx2) floorRowAvx2(m, floorS, floorIdx, floorSlot, nFloor, col);
      else shader.floor4<T>(floorIdx, floorSlot, nFloor, col);
    }
    if (f.radiance) {  // the noise-free values the bytes are made from (expose())
      float* rad = &(*f.radiance)(v, u0)[0];
      for (int j = 0; j < 3 * (u1 - u0); ++j) rad[j] = col[j] * (m.vig[static_cast<size_t>(v) * W + u0 + j / 3] * 255.f);
      continue;
    }
    int u = u0;
    if (f.avx2) u += storeRowAvx2(col, &m.vig[static_cast<size_t>(v) * W + u0], rowNoise + 3 * u0, noiseScale, u1 - u0, img + u0);
    if (lanes)
      for (; u + 4 <= u1; u += 4)
        storePixels4(col + 3 * (u - u0), &m.vig[static_cast<size_t>(v) * W + u], rowNoise + 3 * u, noiseScale, img + u);
    for (; u < u1; ++u) {
      const size_t i = static_cast<size_t>(v) * W + u;
      const float* c = col + 3 * (u - u0);
      const std::int8_t* nz = rowNoise + 3 * u;
      const float vg = m.vig[i] * 255.f;
      cv::Vec3b& px = img[u];
      px[0] = static_cast<std::uint8_t>(std::clamp(c[0] * vg + nz[0] * noiseScale + 0.5f, 0.f, 255.f));
      px[1] = static_cast<std::uint8_t>(std::clamp(c[1] * vg + nz[1] * noiseScale + 0.5f, 0.f, 255.f));
      px[2] = static_cast<std::uint8_t>(std::clamp(c[2] * vg + nz[2] * noiseScale + 0.5f, 0.f, 255.f));
    }
  }
}

template <FloorTexture T, bool kTruth>
void renderTiles(const Renderer::Impl& m, const FrameCtx& f, RenderOutput& out) {
  std::vector<std::uint16_t> all(f.lp.size()), list;
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<std::uint16_t>(k);
  // Near to far (trace() stops at the first primitive beyond its hit); culling keeps the order.
  std::sort(all.begin(), all.end(), [&f](std::uint16_t a, std::uint16_t b) {
    return f.nearH[a] < f.nearH[b] || (f.nearH[a] == f.nearH[b] && a < b);
  });
  std::vector<std::vector<std::uint16_t>> groupLists(static_cast<size_t>(m.groupsX));
  for (auto& g : groupLists) g.reserve(all.size());
  list.reserve(all.size());
  // Cull by group of tiles, then each tile from its group's list: the same
  // per-tile lists as culling every tile against all primitives. Tiles go in
  // rows across the image, so that the per-pixel tables and the noise rows are
  // read in long runs.
  for (int gy = 0; gy < m.groupsY; ++gy) {
    for (int gx = 0; gx < m.groupsX; ++gx)
      cullCone(m.groups[static_cast<size_t>(gy) * m.groupsX + gx], f.spheres, all, groupLists[gx]);
    const int ty1 = std::min(m.tilesY, (gy + 1) * kGroup);
    for (int ty = gy * kGroup; ty < ty1; ++ty)
      for (int tx = 0; tx < m.tilesX; ++tx) {
        cullCone(m.tiles[static_cast<size_t>(ty) * m.tilesX + tx], f.spheres, groupLists[tx / kGroup], list);
        if (list.empty()) renderTile<T, false, kTruth>(m, f, tx, ty, list, out);
        else renderTile<T, true, kTruth>(m, f, tx, ty, list, out);
      }
  }
}

template <bool kTruth>
void renderFrame(const Renderer::Impl& m, const FrameCtx& f, RenderOutput& out) {
  switch (m.world.floor.texture) {
    case FloorTexture::Plain: renderTiles<FloorTexture::Plain, kTruth>(m, f, out); break;
    case FloorTexture::Tiles: renderTiles<FloorTexture::Tiles, kTruth>(m, f, out); break;
    case FloorTexture::Checker: renderTiles<FloorTexture::Checker, kTruth>(m, f, out); break;
    case FloorTexture::Carpet: renderTiles<FloorTexture::Carpet, kTruth>(m, f, out); break;
    case FloorTexture::Pattern: renderTiles<FloorTexture::Pattern, kTruth>(m, f, out); break;
  }
}

}  // namespace

void Renderer::render(const Pose2D& robotPose, RenderOutput& out, std::uint64_t noiseSeed,
                      const std::vector<MoverPose>& movers) const {
  const Impl& m = *impl_;
  out.image.create(m.H, m.W);
  out.label.create(m.H, m.W);
  out.depth_m.create(m.H, m.W);
  out.objectId.create(m.H, m.W);
  renderFrame<true>(m, frameContext(m, robotPose, noiseSeed, movers), out);
}

void Renderer::renderRadiance(const Pose2D& robotPose, cv::Mat3f& radiance, const std::vector<MoverPose>& movers) const {
  const Impl& m = *impl_;
  RenderOutput out;
  out.image.create(m.H, m.W);  // written only by the tile loop's byte path: untouched here
  radiance.create(m.H, m.W);
  FrameCtx f = frameContext(m, robotPose, 0, movers);
  f.radiance = &radiance;
  renderFrame<false>(m, f, out);
}

void Renderer::expose(const cv::Mat3f& radiance, cv::Mat3b& image, std::uint64_t noiseSeed) const {
  const Impl& m = *impl_;
  if (radiance.rows != m.H || radiance.cols != m.W)
    throw std::invalid_argument("Renderer::expose: radiance of another size than the camera's");
  image.create(m.H, m.W);
  const float noiseScale = static_cast<float>(m.world.noiseSigma / kNoiseTableSigma);
  const std::uint64_t seedMix = splitmix64(noiseSeed * 0x9e3779b97f4a7c15ull + 12345);
  for (int v = 0; v < m.H; ++v) {
    const std::int8_t* rowNoise =
        m.noiseTable->data() + (splitmix64(seedMix ^ static_cast<std::uint64_t>(v)) % (m.noiseTable->size() - 3 * m.W));
    exposeRow(&radiance(v, 0)[0], rowNoise, noiseScale, 3 * m.W, &image(v, 0)[0]);
  }
}

void Renderer::setScalarReference(bool on) { impl_->scalarReference = on; }

void Renderer::renderImage(const Pose2D& robotPose, cv::Mat3b& image, std::uint64_t noiseSeed,
                           const std::vector<MoverPose>& movers) const {
  const Impl& m = *impl_;
  RenderOutput out;
  out.image = image;  // shares the buffer when it has the right size already
  out.image.create(m.H, m.W);
  renderFrame<false>(m, frameContext(m, robotPose, noiseSeed, movers), out);
  image = out.image;
}

}  // namespace sightline::sim
