// Filters of the fused obstacle mask that know what an obstacle looks like on
// the floor: it stands up (flat-run filter) and has width (narrow-run filter).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>

#include "flat_runs.hpp"
#include "row_bits.hpp"
#include "sightline/perception/mask_kernels.hpp"
#include "sightline/perception/segmenter.hpp"

namespace sightline {

void transposeMask(const cv::Mat1b& src, cv::Mat1b& dst) {
  CV_Assert(src.data != dst.data || src.empty());
  const int rows = src.rows, cols = src.cols;
  dst.create(cols, rows);
  int r0 = 0;
#if CV_SIMD128
  // 8 x 8 blocks in eight registers: interleaving bytes, then 16-bit and
  // 32-bit lanes of row pairs puts byte (i, j) at (j, i), two output rows per register.
  // (Written out without arrays or loops over the registers: GCC -O2 keeps
  // such arrays on the stack.)
  const size_t out = dst.step[0];
  using cv::v_reinterpret_as_u16;
  using cv::v_reinterpret_as_u32;
  using cv::v_reinterpret_as_u8;
  for (; r0 + 8 <= rows; r0 += 8) {
    const uchar *p0 = src.ptr<uchar>(r0), *p1 = src.ptr<uchar>(r0 + 1), *p2 = src.ptr<uchar>(r0 + 2),
                *p3 = src.ptr<uchar>(r0 + 3), *p4 = src.ptr<uchar>(r0 + 4), *p5 = src.ptr<uchar>(r0 + 5),
                *p6 = src.ptr<uchar>(r0 + 6), *p7 = src.ptr<uchar>(r0 + 7);
    int c0 = 0;
    for (; c0 + 8 <= cols; c0 += 8) {
      cv::v_uint8x16 a0, a1, a2, a3, unused;
      cv::v_zip(cv::v_load_low(p0 + c0), cv::v_load_low(p1 + c0), a0, unused);
      cv::v_zip(cv::v_load_low(p2 + c0), cv::v_load_low(p3 + c0), a1, unused);
      cv::v_zip(cv::v_load_low(p4 + c0), cv::v_load_low(p5 + c0), a2, unused);
      cv::v_zip(cv::v_load_low(p6 + c0), cv::v_load_low(p7 + c0), a3, unused);
      cv::v_uint16x8 b0, b1, b2, b3;
      cv::v_zip(v_reinterpret_as_u16(a0), v_reinterpret_as_u16(a1), b0, b1);
      cv::v_zip(v_reinterpret_as_u16(a2), v_reinterpret_as_u16(a3), b2, b3);
      cv::v_uint32x4 c0r, c1r, c2r, c3r;  // output rows (0, 1), (2, 3), (4, 5), (6, 7)
      cv::v_zip(v_reinterpret_as_u32(b0), v_reinterpret_as_u32(b2), c0r, c1r);
      cv::v_zip(v_reinterpret_as_u32(b1), v_reinterpret_as_u32(b3), c2r, c3r);
      uchar* d = dst.data + static_cast<size_t>(c0) * out + r0;
      cv::v_store_low(d, v_reinterpret_as_u8(c0r));
      cv::v_store_high(d + out, v_reinterpret_as_u8(c0r));
      cv::v_store_low(d + 2 * out, v_reinterpret_as_u8(c1r));
      cv::v_store_high(d + 3 * out, v_reinterpret_as_u8(c1r));
      cv::v_store_low(d + 4 * out, v_reinterpret_as_u8(c2r));
      cv::v_store_high(d + 5 * out, v_reinterpret_as_u8(c2r));
      cv::v_store_low(d + 6 * out, v_reinterpret_as_u8(c3r));
      cv::v_store_high(d + 7 * out, v_reinterpret_as_u8(c3r));
    }
    for (; c0 < cols; ++c0)
      for (int k = 0; k < 8; ++k) dst(c0, r0 + k) = src(r0 + k, c0);
  }
#endif
  for (; r0 < rows; ++r0) {
    const uchar* s = src.ptr<uchar>(r0);
    for (int c = 0; c < cols; ++c) dst(c, r0) = s[c];
  }
}

namespace {
// Per row (at the image centre): the pixel length of width_m on the floor,
// laid sideways (perpendicular to the bearing) or along the bearing.
std::vector<float> floorLengthTable(const GroundModel& ground, double width_m, bool alongBearing) {
  const int W = ground.width(), H = ground.height();
  std::vector<float> t(H, 0.0f);
  const RobotProjector project(ground.camera());
  const int u = W / 2;
  for (int v = 0; v < H; ++v) {
    if (!ground.seesFloor(u, v)) continue;
    const FloorPoint f = ground.floorAtPixel(u, v);
    const double b = f.bearing_rad();
    const double dx = alongBearing ? std::cos(b) : -std::sin(b), dy = alongBearing ? std::sin(b) : std::cos(b);
    const auto a = project({f.x_m, f.y_m, 0.0});
    const auto c = project({f.x_m + width_m * dx, f.y_m + width_m * dy, 0.0});
    if (a && c) t[v] = static_cast<float>(std::hypot(c->x() - a->x(), c->y() - a->y()));
  }
  return t;
}
}  // namespace

std::vector<float> minWidthTable(const GroundModel& ground, double width_m) {
  return floorLengthTable(ground, width_m, false);
}

std::vector<float> minDepthTable(const GroundModel& ground, double width_m) {
  return floorLengthTable(ground, width_m, true);
}

namespace {
// The vertical runs of obstacle pixels of a mask, from its transposed mask
// (row u = image column u): each column's pixels as bits, so that the run
// through one pixel is found a word at a time when it is asked for (the
// narrow-run filter asks for few pixels; a per-pixel table of run lengths cost
// more than the whole filter).
class ColumnRuns {
 public:
  static constexpr std::uint16_t kTall = 0xFFFF;
  void build(const cv::Mat1b& t) {
    cols_ = t.rows;
    h_ = t.cols;
    words_ = detail::bitWords(h_);
    bits_.resize(static_cast<size_t>(cols_) * words_);
    for (int u = 0; u < cols_; ++u) detail::nonzeroBits(t.ptr<uchar>(u), h_, column(u));
  }
  // The length of the vertical run through pixel (v, u), 0 for a free pixel;
  // a run that touches the top or bottom border may continue outside the
  // image and counts as tall (kTall).
  std::uint16_t at(int v, int u) const {
    const std::uint64_t* b = column(u);
    if (!((b[v >> 6] >> (v & 63)) & 1)) return 0;
    const int top = detail::prevBit(b, v, false) + 1, end = detail::nextBit(b, h_, v, false);
    return top == 0 || end == h_ ? kTall : static_cast<std::uint16_t>(std::min(end - top, static_cast<int>(kTall) - 1));
  }

 private:
  std::uint64_t* column(int u) { return bits_.data() + static_cast<size_t>(u) * words_; }
  const std::uint64_t* column(int u) const { return bits_.data() + static_cast<size_t>(u) * words_; }
  int cols_ = 0, h_ = 0, words_ = 0;
  std::vector<std::uint64_t> bits_;
};
}  // namespace

int removeNarrowRuns(cv::Mat1b& mask, const std::vector<float>& minWidthPx, cv::Mat1b* maskT,
                     const std::vector<float>* minDepthPx) {
  if (static_cast<int>(minWidthPx.size()) != mask.rows) return 0;
  if (maskT && (maskT->rows != mask.cols || maskT->cols != mask.rows)) maskT = nullptr;
  if (minDepthPx && static_cast<int>(minDepthPx->size()) != mask.rows) minDepthPx = nullptr;
  const int W = mask.cols;
  thread_local std::vector<std::uint64_t> bits;
  bits.resize(static_cast<size_t>(detail::bitWords(W)));
  // With the depth table, each run's stroke width on the floor counts (see the
  // header): its vertical extent is the tallest column run through it, read
  // before any pixel is cleared so that the order of the rows does not matter.
  thread_local ColumnRuns colRun;
  thread_local cv::Mat1b scratchT;
  if (minDepthPx) {
    const cv::Mat1b* t = maskT;
    if (!t) {
      transposeMask(mask, scratchT);
      t = &scratchT;
    }
    colRun.build(*t);
  }
  uchar* const tData = maskT ? maskT->data : nullptr;
  const size_t tStep = maskT ? maskT->step[0] : 0;
  int cleared = 0;
  for (int v = 0; v < mask.rows; ++v) {
    const float need = minWidthPx[v];
    const float needDepth = minDepthPx ? (*minDepthPx)[v] : 0.0f;
    if (need <= 1.0f) continue;  // a one-pixel obstacle is still an obstacle
    uchar* row = mask.ptr<uchar>(v);
    detail::nonzeroBits(row, W, bits.data());
    // Each run of obstacle pixels, its ends found a word at a time.
    for (int u = 0;;) {
      const int start = detail::nextBit(bits.data(), W, u, true);
      if (start >= W) break;
      u = detail::nextBit(bits.data(), W, start, false);  // one past the run's end
      // Runs touching the image border may continue outside it: keep them.
      if (start == 0 || u >= W) continue;
      const float across = static_cast<float>(u - start);
      bool narrow = across < need;
      if (minDepthPx && !narrow && needDepth > 0.0f) {
        // A floor line of width w crossing the view at any angle: its row run r
        // and column run c satisfy (w_h / r)^2 + (w_v / c)^2 = 1 in units of
        // the floor's horizontal and vertical pixel scales, so w / min_width is
        // 1 / sqrt((need / r)^2 + (needDepth / c)^2).
        // The run is kept as soon as one column through it is clearly tall
        // enough (b well below sqrt(1 - a^2); the 0.2 % margin keeps float
        // rounding from deciding): a wall's first pixel settles it without
        // scanning the whole run, and the decision is the full scan's.
        const float a = need / across;
        const float enough = 1.002f * needDepth / std::sqrt(std::max(1e-12f, 1.0f - a * a));
        std::uint16_t tall = 0;
        for (int k = start; k < u && static_cast<float>(tall) < enough; ++k) tall = std::max(tall, colRun.at(v, k));
        const float b = needDepth / static_cast<float>(tall);
        narrow = a * a + b * b > 1.0f;
      }
      if (narrow) {
        std::memset(row + start, 0, static_cast<size_t>(u - start));
        if (tData)  // (data and step in locals: a byte store may alias the Mat's members)
          for (int k = start; k < u; ++k) tData[static_cast<size_t>(k) * tStep + v] = 0;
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
  return removeFlatRunsMirrored(t, horizon, raisedRow, nullptr);
}

namespace {

// The flat-run filter over the columns of the transposed mask; keep(i, top)
// says whether the run from top whose bottom has table index i stands up.
// The next column's table entries below its horizon are fetched ahead (the
// reads of one column are scattered over its stretch of the table).
template <class T, class Keep>
int flatRuns(cv::Mat1b& t, const std::vector<int>& horizon, const T* table, cv::Mat1b* mask, Keep keep) {
  const int W = t.rows, H = t.cols;
  if (mask && (mask->rows != H || mask->cols != W)) mask = nullptr;
  const size_t mirrorStep = mask ? mask->step[0] : 0;
  thread_local std::vector<std::uint64_t> bits;
  bits.resize(static_cast<size_t>(detail::bitWords(H)));
  int cleared = 0;
  for (int u = 0; u < W; ++u) {
    const int stop = horizon[u];
    uchar* const mirror = mask ? mask->data + u : nullptr;  // column u of the mask
    if (u + 1 < W && horizon[u + 1] < H) {
      const char* from =
          reinterpret_cast<const char*>(table + static_cast<size_t>(u + 1) * H + std::max(0, horizon[u + 1]));
      const char* to = reinterpret_cast<const char*>(table + static_cast<size_t>(u + 2) * H);
      for (; from < to; from += 64) __builtin_prefetch(from);
    }
    if (stop >= H) continue;
    uchar* col = t.ptr<uchar>(u);
    detail::nonzeroBits(col, H, bits.data());
    // Each run from the bottom up, its ends found a word at a time.
    for (int v = H - 1;;) {
      const int bottom = detail::prevBit(bits.data(), v, true);
      if (bottom < stop) break;
      v = detail::prevBit(bits.data(), bottom, false);  // the free pixel above the run
      if (v < stop) break;  // the run reaches the horizon: it continues into what is not floor
      const int top = v + 1;
      // The run must rise at least to where the raised point appears.
      if (!keep(static_cast<size_t>(u) * H + bottom, top)) {
        std::memset(col + top, 0, static_cast<size_t>(bottom - top + 1));
        if (mirror)  // (the Mat's data and step in locals: a byte store may alias them, so they would be reloaded)
          for (int k = top; k <= bottom; ++k) mirror[static_cast<size_t>(k) * mirrorStep] = 0;
        cleared += bottom - top + 1;
      }
    }
  }
  return cleared;
}

}  // namespace

int removeFlatRunsMirrored(cv::Mat1b& t, const std::vector<int>& horizon, const std::vector<float>& raisedRow,
                           cv::Mat1b* mask) {
  const int W = t.rows, H = t.cols;
  if (horizon.size() != static_cast<size_t>(W) || raisedRow.size() != static_cast<size_t>(W) * H) return 0;
  return flatRuns(t, horizon, raisedRow.data(), mask, [&](size_t i, int top) {
    const float need = raisedRow[i];
    return !(std::isnan(need) || static_cast<float>(top) > need + 0.5f);
  });
}

std::vector<std::int16_t> flatRunKeepTable(const std::vector<float>& raisedRow) {
  std::vector<std::int16_t> keep(raisedRow.size());
  for (size_t i = 0; i < raisedRow.size(); ++i) {
    const float s = raisedRow[i] + 0.5f;
    keep[i] = std::isnan(s) || s < -32768.0f ? std::int16_t{-32768}
              : s >= 32767.0f               ? std::int16_t{32767}
                                            : static_cast<std::int16_t>(std::floor(s));
  }
  return keep;
}

int removeFlatRunsMirrored(cv::Mat1b& t, const std::vector<int>& horizon, const std::vector<std::int16_t>& keepTop,
                           cv::Mat1b* mask) {
  const int W = t.rows, H = t.cols;
  if (H >= 32767 || horizon.size() != static_cast<size_t>(W) || keepTop.size() != static_cast<size_t>(W) * H) return 0;
  return flatRuns(t, horizon, keepTop.data(), mask, [&](size_t i, int top) { return top <= keepTop[i]; });
}

}  // namespace sightline
