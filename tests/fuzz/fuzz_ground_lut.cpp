// Ground lookup table (JSON, docs/calibration.md): whatever the text,
// parseGroundLut returns a table or an error message. An accepted table is
// self-consistent (node grid matching the image size and step, one value per
// node, each node all numbers with a positive weight or all null), its lookup
// stays inside the image and the node arrays, a table of physical magnitudes
// gives finite floor points, and it survives a write / read round trip.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sightline/geometry/ground_lut.hpp"

namespace {
bool sameValue(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

void checkTable(const sightline::GroundLut& t) {
  using sightline::GroundLut;
  if (t.imageWidth < 2 || t.imageHeight < 2 || t.step_px < 1) std::abort();
  if (t.nodeCols != GroundLut::nodesFor(t.imageWidth, t.step_px) ||
      t.nodeRows != GroundLut::nodesFor(t.imageHeight, t.step_px))
    std::abort();
  const std::size_t n = static_cast<std::size_t>(t.nodeCols) * static_cast<std::size_t>(t.nodeRows);
  if (t.x_m.size() != n || t.y_m.size() != n || t.w.size() != n) std::abort();
  bool physical = true;  // metres within 1 km, weights within 1e-6..1e6
  for (std::size_t i = 0; i < n; ++i) {
    const bool nx = std::isnan(t.x_m[i]);
    if (nx != std::isnan(t.y_m[i]) || nx != std::isnan(t.w[i])) std::abort();
    if (nx) continue;
    if (!std::isfinite(t.x_m[i]) || !std::isfinite(t.y_m[i]) || !(t.w[i] > 0) || !std::isfinite(t.w[i])) std::abort();
    physical = physical && std::fabs(t.x_m[i]) <= 1e3 && std::fabs(t.y_m[i]) <= 1e3 && t.w[i] >= 1e-6 && t.w[i] <= 1e6;
  }
  // Corners, edges, centre, just outside, and a non-number: ASan checks the indexing.
  const double W = t.imageWidth - 1, H = t.imageHeight - 1;
  const double us[] = {0, 0.5, W / 3, W / 2, W - 0.25, W, W + 0.5, -0.5, NAN};
  const double vs[] = {0, 0.75, H / 2, H, H + 1, -1, NAN};
  for (double u : us)
    for (double v : vs) {
      const auto p = t.lookup(u, v);
      const bool inside = u >= 0 && v >= 0 && u <= W && v <= H;
      if (p && !inside) std::abort();
      if (p && physical && (!std::isfinite(p->x()) || !std::isfinite(p->y()))) std::abort();
    }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string error;
  const auto t = sightline::parseGroundLut(text, error);
  if (!t) {
    if (error.empty()) std::abort();  // refused without a reason
    return 0;
  }
  checkTable(*t);
  std::string error2;
  const auto back = sightline::parseGroundLut(sightline::groundLutToJson(*t), error2);
  if (!back) std::abort();  // what the program writes it must read
  if (back->imageWidth != t->imageWidth || back->imageHeight != t->imageHeight || back->step_px != t->step_px ||
      back->source != t->source)
    std::abort();
  for (std::size_t i = 0; i < t->x_m.size(); ++i)
    if (!sameValue(back->x_m[i], t->x_m[i]) || !sameValue(back->y_m[i], t->y_m[i]) || !sameValue(back->w[i], t->w[i]))
      std::abort();
  return 0;
}
