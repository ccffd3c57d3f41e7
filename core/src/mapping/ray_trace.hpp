#pragma once
// Cells crossed by a segment in a square grid (internal to the mapping module).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace sightline::detail {

// Calls visit(col, row) once for every cell of a side×side grid that the
// segment (u0, v0)–(u1, v1) crosses, in order from the start. Coordinates are
// in cell units: cell (col, row) covers [col, col+1) × [row, row+1). The
// segment is first clipped to the grid (Liang–Barsky), so a far end point
// costs no more than the grid; the traversal is Amanatides & Woo's.
template <typename Visit>
void traceCells(double u0, double v0, double u1, double v1, int side, Visit&& visit) {
  if (!(std::isfinite(u0) && std::isfinite(v0) && std::isfinite(u1) && std::isfinite(v1)) || side <= 0) return;
  const double m = side;
  double du = u1 - u0, dv = v1 - v0, t0 = 0, t1 = 1;
  const double p[4] = {-du, du, -dv, dv}, q[4] = {u0, m - u0, v0, m - v0};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] < 0) return;
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
  }
  if (t0 > t1) return;
  const double a = u0, b = v0;
  u0 = a + t0 * du;
  v0 = b + t0 * dv;
  u1 = a + t1 * du;
  v1 = b + t1 * dv;
  du = u1 - u0;
  dv = v1 - v0;
  const int last = side - 1;
  int i = std::clamp(static_cast<int>(std::floor(u0)), 0, last);
  int j = std::clamp(static_cast<int>(std::floor(v0)), 0, last);
  const int ie = std::clamp(static_cast<int>(std::floor(u1)), 0, last);
  const int je = std::clamp(static_cast<int>(std::floor(v1)), 0, last);
  const int steps = std::abs(ie - i) + std::abs(je - j);
  constexpr double inf = std::numeric_limits<double>::infinity();
  const int si = du > 0 ? 1 : -1, sj = dv > 0 ? 1 : -1;
  const double tdu = du != 0 ? 1.0 / std::abs(du) : inf, tdv = dv != 0 ? 1.0 / std::abs(dv) : inf;
  double tmu = du > 0 ? (i + 1 - u0) * tdu : du < 0 ? (u0 - i) * tdu : inf;
  double tmv = dv > 0 ? (j + 1 - v0) * tdv : dv < 0 ? (v0 - j) * tdv : inf;
  const unsigned us = static_cast<unsigned>(side);
  for (int k = 0; k <= steps; ++k) {
    // Rounding can take the last step one cell off the grid; such a cell is skipped.
    if (static_cast<unsigned>(i) < us && static_cast<unsigned>(j) < us) visit(i, j);
    if (tmu < tmv) {
      tmu += tdu;
      i += si;
    } else {
      tmv += tdv;
      j += sj;
    }
  }
}

}  // namespace sightline::detail
