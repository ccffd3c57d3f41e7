#pragma once
// Test helper: the floor area the robot can reach from its start pose (its
// centre's free configuration space, flood-filled on a grid).
#include <cmath>
#include <vector>

#include "sightline/sim/sim_robot.hpp"

namespace sightline::sim::test {

// Area (m^2) of the cells reachable from the start within the box [lo, hi],
// static obstacles only; 0 if the start itself is blocked.
inline double reachableArea(const Scenario& s, Eigen::Vector2d lo, Eigen::Vector2d hi, double cell = 0.05) {
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)), ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell));
  auto free = [&](int i, int j) {
    return !discCollides(s.world, lo.x() + (i + 0.5) * cell, lo.y() + (j + 0.5) * cell, s.robot.radius_m);
  };
  const int si = static_cast<int>((s.start.x_m - lo.x()) / cell), sj = static_cast<int>((s.start.y_m - lo.y()) / cell);
  if (si < 0 || sj < 0 || si >= nx || sj >= ny || !free(si, sj)) return 0;
  std::vector<char> seen(static_cast<size_t>(nx) * ny, 0);
  std::vector<std::pair<int, int>> stack{{si, sj}};
  seen[static_cast<size_t>(sj) * nx + si] = 1;
  int count = 0;
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    ++count;
    const int di[] = {1, -1, 0, 0}, dj[] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int a = i + di[k], b = j + dj[k];
      if (a < 0 || b < 0 || a >= nx || b >= ny || seen[static_cast<size_t>(b) * nx + a]) continue;
      seen[static_cast<size_t>(b) * nx + a] = 1;
      if (free(a, b)) stack.emplace_back(a, b);
    }
  }
  return count * cell * cell;
}

// Bounding box of the scenario's walls.
inline void wallBounds(const Scenario& s, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  lo = Eigen::Vector2d(1e9, 1e9), hi = -lo;
  for (const auto& w : s.world.walls) {
    lo = lo.cwiseMin(w.a).cwiseMin(w.b);
    hi = hi.cwiseMax(w.a).cwiseMax(w.b);
  }
}

}  // namespace sightline::sim::test
