#pragma once
// Ray against the frame's primitives (renderer.cpp per pixel; render_avx2.cpp
// eight rays at once, falling back to these per lane for all but walls).
#include "render_floor.hpp"

namespace sightline::sim::render {

struct Ray {
  float rx, ry, rs, ris;
  const float* q;  // 1 + s^2, read only for balls
};
struct Hit {
  float best;     // ray parameter of the nearest hit (floor distance when no object)
  int prim = -1;  // index into the frame's LocalPrims, -1 = floor or nothing
  int face = 0;   // 0 side, 1 top, 2 ball
  float nx = 0, ny = 0;
};

// Is a hit at t on primitive k nearer than h? Equal distances go to the lower
// index, as when every primitive was tested in index order; the floor (prim -1)
// keeps its ties.
SL_HOT_INLINE bool nearer(float t, int k, const Hit& h) { return t < h.best || (t == h.best && k < h.prim); }

SL_HOT_INLINE void hitWall(const LocalPrim& l, const Ray& r, int k, Hit& h) {
  const float den = r.rx * l.p3 - r.ry * l.p2;
  if (std::abs(den) < 1e-9f) return;
  const float inv = 1.0f / den;
  const float t = (l.p0 * l.p3 - l.p1 * l.p2) * inv;
  const float f = (l.p0 * r.ry - l.p1 * r.rx) * inv;
  if (f < 0 || f > 1 || t <= 1e-4f || !nearer(t, k, h)) return;
  const float z = r.rs * t;
  if (z < l.z0 || z > l.z1) return;
  h.best = t, h.prim = k, h.face = 0;
  // Wall normal facing the camera.
  const float len = std::sqrt(l.p2 * l.p2 + l.p3 * l.p3);
  h.nx = -l.p3 / len, h.ny = l.p2 / len;
  if (h.nx * r.rx + h.ny * r.ry > 0) h.nx = -h.nx, h.ny = -h.ny;
}

// Horizontal interval of the ray in a box footprint, with the entry face's normal.
SL_HOT_INLINE bool boxInterval(const LocalPrim& l, const Ray& r, float& tin, float& tout, float& fnx, float& fny) {
  const float dx = l.p2 * r.rx + l.p3 * r.ry, dy = -l.p3 * r.rx + l.p2 * r.ry;
  float tx0, tx1, ty0, ty1;
  if (std::abs(dx) < 1e-9f) {
    if (std::abs(l.p0) > l.p4) return false;
    tx0 = -kInf, tx1 = kInf;
  } else {
    const float id = 1.0f / dx;
    tx0 = (-l.p4 - l.p0) * id, tx1 = (l.p4 - l.p0) * id;
    if (tx0 > tx1) std::swap(tx0, tx1);
  }
  if (std::abs(dy) < 1e-9f) {
    if (std::abs(l.p1) > l.p5) return false;
    ty0 = -kInf, ty1 = kInf;
  } else {
    const float id = 1.0f / dy;
    ty0 = (-l.p5 - l.p1) * id, ty1 = (l.p5 - l.p1) * id;
    if (ty0 > ty1) std::swap(ty0, ty1);
  }
  tin = std::max(tx0, ty0), tout = std::min(tx1, ty1);
  if (tin > tout) return false;
  // Face normal in the box frame, rotated back to the robot frame.
  float bnx = 0, bny = 0;
  if (tx0 > ty0) bnx = dx > 0 ? -1.f : 1.f;
  else bny = dy > 0 ? -1.f : 1.f;
  fnx = l.p2 * bnx - l.p3 * bny, fny = l.p3 * bnx + l.p2 * bny;
  return true;
}

SL_HOT_INLINE void hitBall(const LocalPrim& l, const Ray& r, int k, Hit& h) {
  const float B = r.rx * l.p0 + r.ry * l.p1 + r.rs * l.p4;
  const float qq = *r.q;
  const float disc = B * B - qq * l.p2;
  if (disc < 0) return;
  const float t = (B - std::sqrt(disc)) / qq;
  if (t <= 1e-4f || !nearer(t, k, h)) return;
  h.best = t, h.prim = k, h.face = 2;
}

// A vertical prism (box or cylinder) entered over [tin, tout] horizontally:
// clip by its height range; the top face when entered through it.
SL_HOT_INLINE void hitPrism(const LocalPrim& l, const Ray& r, int k, float tin, float tout, float fnx, float fny,
                            Hit& h) {
  float hz0 = l.z0 * r.ris, hz1 = l.z1 * r.ris;
  if (hz0 > hz1) std::swap(hz0, hz1);
  const float enter = std::max(tin, hz0), exit = std::min(tout, hz1);
  if (enter > exit || enter <= 1e-4f || !nearer(enter, k, h)) return;
  h.best = enter, h.prim = k;
  if (hz0 > tin) {
    h.face = 1;
  } else {
    h.face = 0;
    if (l.kind == Prim::CylK) fnx = (r.rx * enter - l.p0) / l.p5, fny = (r.ry * enter - l.p1) / l.p5;
    h.nx = fnx, h.ny = fny;
  }
}

// `list` is in order of nearH, the horizontal distance from the camera to each
// primitive's bounding sphere (-inf inside it). Once that distance is clearly
// beyond the nearest hit so far (a margin far above float rounding), no further
// primitive can be hit first, so the loop ends; nearer() keeps ties as in index
// order, so the result is the same as testing every primitive.
// One primitive against the ray: `h` becomes its hit if that is nearer.
SL_HOT_INLINE void hitPrim(const LocalPrim& l, const Ray& r, int k, Hit& h) {
  float tin, tout, fnx = 0, fny = 0;
  if (l.kind == Prim::WallK) {
    hitWall(l, r, k, h);
    return;
  } else if (l.kind == Prim::BoxK) {
    if (!boxInterval(l, r, tin, tout, fnx, fny)) return;
  } else if (l.kind == Prim::CylK) {
    const float b = r.rx * l.p0 + r.ry * l.p1;
    const float disc = b * b - l.p2;
    if (disc < 0) return;
    const float sq = std::sqrt(disc);
    tin = b - sq, tout = b + sq;
  } else {
    hitBall(l, r, k, h);
    return;
  }
  hitPrism(l, r, k, tin, tout, fnx, fny, h);
}

SL_HOT_INLINE Hit trace(const Ray& r, float floorT, const std::uint16_t* list, std::size_t n, const LocalPrim* lp,
                        const float* nearH) {
  Hit h;
  h.best = floorT;
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint16_t k = list[j];
    if (nearH[k] > h.best * 1.001f + 1e-3f) break;
    hitPrim(lp[k], r, k, h);
  }
  return h;
}

}  // namespace sightline::sim::render
