#include "sightline/mapping/local_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include "ray_trace.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const BoolParam kMapAccumulate{"map.accumulate"};
const DoubleParam kMapClampLogodds{"map.clamp_logodds"};
const DoubleParam kMapDecayPerS{"map.decay_per_s"};
const DoubleParam kMapFreeLogodds{"map.free_logodds"};
const DoubleParam kMapHitLogodds{"map.hit_logodds"};
const DoubleParam kMapMissLogodds{"map.miss_logodds"};
const DoubleParam kMapOccupiedLogodds{"map.occupied_logodds"};
const DoubleParam kMapResolutionM{"map.resolution_m"};
const DoubleParam kMapSizeM{"map.size_m"};
}  // namespace

LocalMapSettings LocalMapSettings::fromParams(const ParamValues& p) {
  LocalMapSettings s;
  s.accumulate = p.get(kMapAccumulate);
  s.size_m = p.get(kMapSizeM);
  s.resolution_m = p.get(kMapResolutionM);
  s.hit_logodds = p.get(kMapHitLogodds);
  s.miss_logodds = p.get(kMapMissLogodds);
  s.clamp_logodds = p.get(kMapClampLogodds);
  s.decay_per_s = p.get(kMapDecayPerS);
  s.occupied_logodds = p.get(kMapOccupiedLogodds);
  s.free_logodds = p.get(kMapFreeLogodds);
  return s;
}

namespace {
// Odometry beyond a thousand kilometres is a glitch, not a place to map.
bool usablePose(const Pose2D& p) {
  return std::abs(p.x_m) < 1e6 && std::abs(p.y_m) < 1e6 && std::isfinite(p.theta_rad);
}

// row[col] = grid(Y >> 16, X >> 16) for X = x + col dx, Y = y + col dy (16.16
// fixed point, every cell known to lie inside the grid, side at most 4096).
// Four cells at a time the index Y' * step + X' is one multiply-add of 16-bit
// halves; the loads stay scalar (no gather in SSE2).
void gatherInside(const cv::Mat1f& grid, std::int64_t x, std::int64_t y, std::int64_t dx, std::int64_t dy, int n,
                  float* row) {
  const float* base = grid.ptr<float>();
  const int step = static_cast<int>(grid.step1());
  int col = 0;
#if CV_SIMD128
  const auto at = [](std::int64_t v0, std::int64_t d, int k) { return static_cast<int>(v0 + k * d); };
  cv::v_int32x4 X(at(x, dx, 0), at(x, dx, 1), at(x, dx, 2), at(x, dx, 3));
  cv::v_int32x4 Y(at(y, dy, 0), at(y, dy, 1), at(y, dy, 2), at(y, dy, 3));
  const cv::v_int32x4 dX = cv::v_setall_s32(static_cast<int>(4 * dx)), dY = cv::v_setall_s32(static_cast<int>(4 * dy));
  const cv::v_uint32x4 high = cv::v_setall_u32(0xFFFF0000u);
  const cv::v_int16x8 coeff = cv::v_reinterpret_as_s16(cv::v_setall_s32(step * 65536 + 1));  // (1, step) pairs
  int idx[4];
  for (; col + 4 <= n; col += 4) {
    const cv::v_uint32x4 pairs = (cv::v_reinterpret_as_u32(Y) & high) | cv::v_shr<16>(cv::v_reinterpret_as_u32(X));
    cv::v_store(idx, cv::v_dotprod(cv::v_reinterpret_as_s16(pairs), coeff));
    row[col] = base[idx[0]];
    row[col + 1] = base[idx[1]];
    row[col + 2] = base[idx[2]];
    row[col + 3] = base[idx[3]];
    X += dX;
    Y += dY;
  }
  x += col * dx;
  y += col * dy;
#endif
  for (; col < n; ++col, x += dx, y += dy)
    row[col] = base[static_cast<size_t>(y >> 16) * static_cast<size_t>(step) + static_cast<size_t>(x >> 16)];
}

// Occupied at or above `occupied`, free at or below `freeBelow` (which wins),
// unknown between (and for NaN), sixteen cells at a time.
void classifyCells(const float* l, int n, float occupied, float freeBelow, unsigned char* out) {
  int i = 0;
#if CV_SIMD128
  const cv::v_float32x4 occ = cv::v_setall_f32(occupied), fb = cv::v_setall_f32(freeBelow);
  const cv::v_uint8x16 unknown = cv::v_setall_u8(OccupancyGrid::Unknown);
  // (No arrays of registers: GCC -O2 keeps those on the stack.)
  const auto ge = [&](const float* x) { return cv::v_reinterpret_as_u32(cv::v_load(x) >= occ); };
  const auto le = [&](const float* x) { return cv::v_reinterpret_as_u32(cv::v_load(x) <= fb); };
  for (; i + 16 <= n; i += 16) {
    const float* x = l + i;
    const cv::v_uint8x16 isOcc = cv::v_pack_b(ge(x), ge(x + 4), ge(x + 8), ge(x + 12));
    const cv::v_uint8x16 isFree = cv::v_pack_b(le(x), le(x + 4), le(x + 8), le(x + 12));
    // Free = 0, Unknown = 128, Occupied = 255: (occupied | 128) & ~free.
    cv::v_store(out + i, (isOcc | unknown) & ~isFree);
  }
#endif
  for (; i < n; ++i) {
    unsigned char c = OccupancyGrid::Unknown;
    c = l[i] >= occupied ? static_cast<unsigned char>(OccupancyGrid::Occupied) : c;
    c = l[i] <= freeBelow ? static_cast<unsigned char>(OccupancyGrid::Free) : c;
    out[i] = c;
  }
}
}  // namespace

void LocalMap::reset() {
  logOdds_.release();
  marks_.release();
  touched_.clear();
  lastT_s_.reset();
  accumulating_ = false;
  frameGrid_ = OccupancyGrid();
  viewCells_ = 0;
}

bool LocalMap::ensureGrid(const LocalMapSettings& s, double x_m, double y_m) {
  const int n = std::max(1, static_cast<int>(std::lround(s.size_m / s.resolution_m)));
  // The view turns with the robot, so the internal grid must hold the view's
  // circumscribed square (side n·√2) wherever the robot is within the margin
  // of the anchor. Even side, so that cell edges fall on multiples of the
  // resolution in the odometry frame.
  const int marginCells = std::max(4, n / 8);
  int m = static_cast<int>(std::ceil(n * std::sqrt(2.0))) + 2 * marginCells + 4;
  m += m % 2;
  if (static_cast<long long>(m) * m > kMaxInternalCells) {
    reset();  // too large to keep in memory: the caller falls back to the per-frame grid
    return false;
  }
  if (!logOdds_.empty() && logOdds_.rows == m && viewCells_ == n && gridRes_m_ == s.resolution_m) return true;
  logOdds_.create(m, m);
  logOdds_.setTo(0);
  marks_.create(m, m);
  marks_.setTo(0);
  touched_.clear();
  touched_.reserve(static_cast<std::size_t>(m) * 4);
  viewCells_ = n;
  gridRes_m_ = s.resolution_m;
  margin_m_ = marginCells * s.resolution_m;
  anchorX_ = std::round(x_m / s.resolution_m) * s.resolution_m;
  anchorY_ = std::round(y_m / s.resolution_m) * s.resolution_m;
  ox_ = anchorX_ - (m / 2) * s.resolution_m;
  oy_ = anchorY_ - (m / 2) * s.resolution_m;
  lastT_s_.reset();
  return true;
}

void LocalMap::recentre(double x_m, double y_m) {
  const double res = s_.resolution_m;
  const int m = logOdds_.rows;
  const double ax = std::round(x_m / res) * res, ay = std::round(y_m / res) * res;
  const long long di = std::llround((ax - anchorX_) / res), dj = std::llround((ay - anchorY_) / res);
  cv::Mat1f next(m, m, 0.0f);
  if (std::llabs(di) < m && std::llabs(dj) < m) {
    // Old cell (j, i) becomes new cell (j - dj, i - di).
    const int w = m - static_cast<int>(std::llabs(di)), h = m - static_cast<int>(std::llabs(dj));
    const cv::Rect src(static_cast<int>(std::max(0LL, di)), static_cast<int>(std::max(0LL, dj)), w, h);
    const cv::Rect dst(static_cast<int>(std::max(0LL, -di)), static_cast<int>(std::max(0LL, -dj)), w, h);
    logOdds_(src).copyTo(next(dst));
  }
  logOdds_ = next;
  anchorX_ = ax;
  anchorY_ = ay;
  ox_ = ax - (m / 2) * res;
  oy_ = ay - (m / 2) * res;
}

bool LocalMap::odomCell(double x_m, double y_m, int& row, int& col) const {
  if (logOdds_.empty()) return false;
  const double u = std::floor((x_m - ox_) / s_.resolution_m), v = std::floor((y_m - oy_) / s_.resolution_m);
  if (!(u >= 0 && u < logOdds_.cols && v >= 0 && v < logOdds_.rows)) return false;
  row = static_cast<int>(v);
  col = static_cast<int>(u);
  return true;
}

void LocalMap::mark(int row, int col, std::uint8_t what) {
  const int m = marks_.cols;
  if (row < 0 || col < 0 || row >= m || col >= m) return;
  std::uint8_t& k = marks_(row, col);
  if (k == 0) touched_.push_back(row * m + col);
  k = std::max(k, what);  // occupied wins over free within one frame
}

void LocalMap::traceFree(double x0, double y0, double x1, double y1) {
  const double res = s_.resolution_m;
  const int side = marks_.cols;
  std::uint8_t* mk = marks_.ptr<std::uint8_t>();
  // Inline marking (not mark()): this is where the map spends its time.
  detail::traceCells((x0 - ox_) / res, (y0 - oy_) / res, (x1 - ox_) / res, (y1 - oy_) / res, side, [&](int i, int j) {
    const int idx = j * side + i;
    if (mk[idx] == 0) {
      mk[idx] = 1;
      touched_.push_back(idx);
    }
  });
}

void LocalMap::update(const std::vector<FloorContact>& contacts, const std::optional<Pose2D>& odomPose, double t_s,
                      const LocalMapSettings& s) {
  if (!s.accumulate && !logOdds_.empty()) reset();  // switching accumulation back on starts from a clean map
  s_ = s;
  accumulating_ = s.accumulate && odomPose && usablePose(*odomPose) && ensureGrid(s, odomPose->x_m, odomPose->y_m);
  if (!accumulating_) {
    frameGrid_ = OccupancyGrid(s.size_m, s.resolution_m);
    frameGrid_.integrate(contacts);
    return;
  }
  pose_ = *odomPose;

  // Old evidence fades toward unknown (log-odds 0) with the time elapsed.
  if (lastT_s_ && std::isfinite(t_s) && t_s > *lastT_s_ && s.decay_per_s > 0) {
    const double keep = std::exp(-s.decay_per_s * (t_s - *lastT_s_));
    logOdds_ *= keep;
  }
  if (std::isfinite(t_s)) lastT_s_ = t_s;

  if (std::abs(pose_.x_m - anchorX_) > margin_m_ || std::abs(pose_.y_m - anchorY_) > margin_m_)
    recentre(pose_.x_m, pose_.y_m);

  // This frame's observation per cell (free along each ray, occupied at each
  // contact), then one log-odds step per observed cell.
  const double c = std::cos(pose_.theta_rad), sn = std::sin(pose_.theta_rad);
  const auto toOdom = [&](const FloorPoint& p, double& x, double& y) {
    x = pose_.x_m + c * p.x_m - sn * p.y_m;
    y = pose_.y_m + sn * p.x_m + c * p.y_m;
    return std::isfinite(x) && std::isfinite(y);
  };
  // Neighbouring image columns often give rays that start and end in the same
  // cells (at 640 columns and 60° they are 5 mm apart at 3 m); they cross the
  // same cells, so only the first of such a run is traced.
  long long prevStart = -1, prevEnd = -1;
  const auto cellKey = [&](double x, double y) {
    const double u = std::floor((x - ox_) / s.resolution_m), v = std::floor((y - oy_) / s.resolution_m);
    return std::abs(u) < 1e9 && std::abs(v) < 1e9 ? static_cast<long long>(v) * 4000000000LL + static_cast<long long>(u)
                                                  : -2LL;
  };
  for (const auto& k : contacts) {
    double x0, y0, x1, y1;
    if (!toOdom(k.nearest, x0, y0) || !toOdom(k.point, x1, y1)) continue;
    const long long a = cellKey(x0, y0), b = cellKey(x1, y1);
    if (a == prevStart && b == prevEnd && a != -2LL && b != -2LL) continue;
    prevStart = a;
    prevEnd = b;
    traceFree(x0, y0, x1, y1);
  }
  for (const auto& k : contacts) {
    double x, y;
    int row, col;
    if (k.hit && toOdom(k.point, x, y) && odomCell(x, y, row, col)) mark(row, col, 2);
  }
  const float hit = static_cast<float>(s.hit_logodds), miss = static_cast<float>(s.miss_logodds);
  const float lim = static_cast<float>(s.clamp_logodds);
  float* l = logOdds_.ptr<float>();
  std::uint8_t* mk = marks_.ptr<std::uint8_t>();
  for (const int idx : touched_) {
    l[idx] = std::clamp(l[idx] + (mk[idx] == 2 ? hit : -miss), -lim, lim);
    mk[idx] = 0;
  }
  touched_.clear();
}

OccupancyGrid LocalMap::toOccupancyGrid() const {
  if (!accumulating_) {
    if (frameGrid_.cells().empty()) return OccupancyGrid(s_.size_m, s_.resolution_m);
    OccupancyGrid g(frameGrid_.size_m(), frameGrid_.resolution_m());
    frameGrid_.cells().copyTo(g.cells());
    return g;
  }
  OccupancyGrid g(s_.size_m, s_.resolution_m);
  const int n = g.cellsPerSide();
  const double res = s_.resolution_m, a = g.size_m() / 2 - 0.5 * res;
  const double c = std::cos(pose_.theta_rad), sn = std::sin(pose_.theta_rad);
  // View cell (row r, col c) has its centre at robot (a - r·res, a - c·res);
  // this affine map sends it to the internal grid in pixel units (integer =
  // cell centre).
  const cv::Matx23d toInternal(sn, -c, (pose_.x_m - ox_) / res + (c - sn) * a / res - 0.5,  //
                               -c, -sn, (pose_.y_m - oy_) / res + (sn + c) * a / res - 0.5);
  // Nearest internal cell per view cell, classified in the same pass (no float
  // view image). The coordinates step along a row in 16.16 fixed point, offset
  // so that they stay positive (rounding = adding one half, then truncating).
  constexpr int kFrac = 16;
  constexpr std::int64_t kOne = std::int64_t{1} << kFrac, kOffsetCells = std::int64_t{1} << 24;
  auto fixed = [](double x) { return static_cast<std::int64_t>(std::llround(x * static_cast<double>(kOne))); };
  const std::int64_t dx = fixed(toInternal(0, 0)), dy = fixed(toInternal(1, 0));
  const int m = logOdds_.rows;
  const float occupied = static_cast<float>(s_.occupied_logodds), freeBelow = static_cast<float>(-s_.free_logodds);
  const std::int64_t lastCol = n - 1;
  const auto insideFixed = [&](std::int64_t x) {
    const auto xi = static_cast<std::uint64_t>((x >> kFrac) - kOffsetCells);
    return xi < static_cast<std::uint64_t>(m);
  };
  thread_local std::vector<float> rowLogOdds;  // one view row's log-odds, reused
  rowLogOdds.resize(static_cast<size_t>(n));
  float* row = rowLogOdds.data();
  for (int r = 0; r < n; ++r) {
    std::int64_t x = fixed(toInternal(0, 1) * r + toInternal(0, 2) + 0.5) + kOffsetCells * kOne;
    std::int64_t y = fixed(toInternal(1, 1) * r + toInternal(1, 2) + 0.5) + kOffsetCells * kOne;
    // The coordinates are linear in the column: when both ends of the row are
    // inside the internal grid, every cell between is (the usual case: the grid
    // holds the view by construction), and the loop needs no bounds test.
    if (insideFixed(x) && insideFixed(y) && insideFixed(x + lastCol * dx) && insideFixed(y + lastCol * dy)) {
      gatherInside(logOdds_, x - kOffsetCells * kOne, y - kOffsetCells * kOne, dx, dy, n, row);
    } else {
      for (int col = 0; col < n; ++col, x += dx, y += dy) {
        const auto xi = static_cast<std::uint64_t>((x >> kFrac) - kOffsetCells);
        const auto yi = static_cast<std::uint64_t>((y >> kFrac) - kOffsetCells);
        const bool inside = xi < static_cast<std::uint64_t>(m) && yi < static_cast<std::uint64_t>(m);
        row[col] = inside ? logOdds_(static_cast<int>(yi), static_cast<int>(xi)) : 0.0f;
      }
    }
    classifyCells(row, n, occupied, freeBelow, g.cells().ptr<unsigned char>(r));
  }
  return g;
}

double LocalMap::logOddsAtOdom(double x_m, double y_m) const {
  int r, c;
  if (!odomCell(x_m, y_m, r, c)) return 0;
  return logOdds_(r, c);
}

double LocalMap::logOddsAtRobot(double x_m, double y_m) const {
  const double c = std::cos(pose_.theta_rad), sn = std::sin(pose_.theta_rad);
  return logOddsAtOdom(pose_.x_m + c * x_m - sn * y_m, pose_.y_m + sn * x_m + c * y_m);
}

}  // namespace sightline
