// Filters of the fused obstacle mask that know what an obstacle looks like on
// the floor: it stands up (flat-run filter) and has width (narrow-run filter).
#include <cmath>
#include <cstdint>
#include <cstring>

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>

#include "sightline/perception/segmenter.hpp"

namespace sightline {

void transposeMask(const cv::Mat1b& src, cv::Mat1b& dst) {
  CV_Assert(src.data != dst.data || src.empty());
  const int rows = src.rows, cols = src.cols;
  dst.create(cols, rows);
  int r0 = 0;
#if CV_SIMD128
  // 16 x 16 blocks: four rounds of interleaving row k with row k + 8 put
  // byte (i, j) at (j, i) — a perfect shuffle applied log2(16) times.
  for (; r0 + 16 <= rows; r0 += 16) {
    int c0 = 0;
    for (; c0 + 16 <= cols; c0 += 16) {
      cv::v_uint8x16 a[16], b[16];
      const uchar* in = src.ptr<uchar>(r0) + c0;
      for (int k = 0; k < 16; ++k) a[k] = cv::v_load(in + k * src.step[0]);
      // Two rounds a -> b -> a, twice (no copies between the rounds).
      for (int twice = 0; twice < 2; ++twice) {
        for (int k = 0; k < 8; ++k) cv::v_zip(a[k], a[k + 8], b[2 * k], b[2 * k + 1]);
        for (int k = 0; k < 8; ++k) cv::v_zip(b[k], b[k + 8], a[2 * k], a[2 * k + 1]);
      }
      uchar* out = dst.ptr<uchar>(c0) + r0;
      for (int k = 0; k < 16; ++k) cv::v_store(out + k * dst.step[0], a[k]);
    }
    for (; c0 < cols; ++c0)
      for (int k = 0; k < 16; ++k) dst(c0, r0 + k) = src(r0 + k, c0);
  }
#endif
  for (; r0 < rows; ++r0) {
    const uchar* s = src.ptr<uchar>(r0);
    for (int c = 0; c < cols; ++c) dst(c, r0) = s[c];
  }
}

std::vector<float> minWidthTable(const GroundModel& ground, double width_m) {
  const int W = ground.width(), H = ground.height();
  std::vector<float> t(H, 0.0f);
  const RobotProjector project(ground.camera());
  const int u = W / 2;
  for (int v = 0; v < H; ++v) {
    if (!ground.seesFloor(u, v)) continue;
    const FloorPoint f = ground.floorAtPixel(u, v);
    // Offset the floor point sideways (perpendicular to its bearing) by the width.
    const double b = f.bearing_rad();
    const auto a = project({f.x_m, f.y_m, 0.0});
    const auto c = project({f.x_m - width_m * std::sin(b), f.y_m + width_m * std::cos(b), 0.0});
    if (a && c) t[v] = static_cast<float>(std::hypot(c->x() - a->x(), c->y() - a->y()));
  }
  return t;
}

int removeNarrowRuns(cv::Mat1b& mask, const std::vector<float>& minWidthPx, cv::Mat1b* maskT) {
  if (static_cast<int>(minWidthPx.size()) != mask.rows) return 0;
  if (maskT && (maskT->rows != mask.cols || maskT->cols != mask.rows)) maskT = nullptr;
  int cleared = 0;
  for (int v = 0; v < mask.rows; ++v) {
    const float need = minWidthPx[v];
    if (need <= 1.0f) continue;  // a one-pixel obstacle is still an obstacle
    uchar* row = mask.ptr<uchar>(v);
    int u = 0;
    while (u < mask.cols) {
      if (u + 8 <= mask.cols) {  // free stretches eight bytes at a time
        std::uint64_t word;
        std::memcpy(&word, row + u, 8);
        if (word == 0) {
          u += 8;
          continue;
        }
      }
      if (!row[u]) {
        ++u;
        continue;
      }
      const int start = u;
      while (u < mask.cols && row[u]) ++u;
      // Runs touching the image border may continue outside it: keep them.
      if (start > 0 && u < mask.cols && static_cast<float>(u - start) < need) {
        std::memset(row + start, 0, static_cast<size_t>(u - start));
        if (maskT)
          for (int k = start; k < u; ++k) (*maskT)(k, v) = 0;
        cleared += u - start;
      }
    }
  }
  return cleared;
}

std::vector<float> raisedRowTable(const GroundModel& ground, double height_m) {
  const int W = ground.width(), H = ground.height();
  std::vector<float> t(static_cast<size_t>(W) * H, NAN);
  const RobotProjector project(ground.camera());
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!ground.seesFloor(u, v)) continue;
      const FloorPoint f = ground.floorAtPixel(u, v);
      const auto px = project({f.x_m, f.y_m, height_m});
      // Points above the camera's height never appear lower than the horizon: -inf means "any run is too short".
      t[static_cast<size_t>(u) * H + v] = px ? static_cast<float>(px->y()) : -INFINITY;
    }
  return t;
}

int removeFlatRuns(cv::Mat1b& mask, const GroundModel& ground, const std::vector<float>& raisedRow) {
  if (mask.cols != ground.width() || mask.rows != ground.height()) return 0;
  thread_local cv::Mat1b t;
  transposeMask(mask, t);
  const int cleared = removeFlatRunsTransposed(t, ground, raisedRow);
  if (cleared) transposeMask(t, mask);
  return cleared;
}

int removeFlatRunsTransposed(cv::Mat1b& t, const GroundModel& ground, const std::vector<float>& raisedRow) {
  if (t.rows != ground.width() || t.cols != ground.height()) return 0;
  return removeFlatRunsTransposed(t, ground.horizonRow(), raisedRow);
}

int removeFlatRunsTransposed(cv::Mat1b& t, const std::vector<int>& horizon, const std::vector<float>& raisedRow) {
  const int W = t.rows, H = t.cols;
  if (horizon.size() != static_cast<size_t>(W) || raisedRow.size() != static_cast<size_t>(W) * H) return 0;
  int cleared = 0;
  for (int u = 0; u < W; ++u) {
    const int stop = horizon[u];
    if (stop >= H) continue;
    uchar* col = t.ptr<uchar>(u);
    int v = H - 1;
    while (v >= stop) {
      // Free stretches (most of a column) are skipped eight bytes at a time.
      if (v - 7 >= stop) {
        std::uint64_t word;
        std::memcpy(&word, col + v - 7, 8);
        if (word == 0) {
          v -= 8;
          continue;
        }
      }
      if (!col[v]) {
        --v;
        continue;
      }
      const int bottom = v;
      // Obstacle stretches (a wall filling the column) likewise.
      for (std::uint64_t word; v - 7 >= stop; v -= 8) {
        std::memcpy(&word, col + v - 7, 8);
        if (word != ~std::uint64_t{0}) break;
      }
      while (v >= stop && col[v]) --v;
      if (v < stop) break;  // the run reaches the horizon: it continues into what is not floor
      const int top = v + 1;
      const float need = raisedRow[static_cast<size_t>(u) * H + bottom];
      // The run must rise at least to where the raised point appears.
      if (std::isnan(need) || static_cast<float>(top) > need + 0.5f) {
        std::memset(col + top, 0, static_cast<size_t>(bottom - top + 1));
        cleared += bottom - top + 1;
      }
    }
  }
  return cleared;
}

}  // namespace sightline
