// Floor contacts: per image column, the lowest obstacle run below the horizon
// and its floor point through the ground model.
#include <algorithm>
#include <cstdint>
#include <cstring>

#include <opencv2/core.hpp>

#include "sightline/perception/segmenter.hpp"

namespace sightline {

std::vector<int> contactRowsPerColumn(const cv::Mat1b& mask, const GroundModel& ground, int minRun_px) {
  // Columns become contiguous rows of the transposed mask, so the bottom-up
  // scan of a free column skips eight zero bytes at a time.
  thread_local cv::Mat1b t;
  transposeMask(mask, t);
  return contactRowsPerColumnTransposed(t, ground, minRun_px);
}

std::vector<int> contactRowsPerColumnTransposed(const cv::Mat1b& t, const GroundModel& ground, int minRun_px) {
  const int W = t.rows, H = t.cols;
  const std::vector<int>& horizon = ground.horizonRow();
  minRun_px = std::max(1, minRun_px);
  std::vector<int> contact(W, -1);
  for (int u = 0; u < W; ++u) {
    const int stop = horizon[u];  // rows below it see the floor
    if (stop >= H) continue;      // the column never sees the floor
    const uchar* col = t.ptr<uchar>(u);
    int v = H - 1, run = 0, start = -1;
    while (v >= stop) {
      if (run == 0 && v - 7 >= stop) {
        std::uint64_t word;
        std::memcpy(&word, col + v - 7, 8);
        if (word == 0) {
          v -= 8;
          continue;
        }
      }
      if (col[v]) {
        if (run++ == 0) start = v;
        if (run >= minRun_px) break;
      } else {
        run = 0;
      }
      --v;
    }
    // A run that reaches the horizon continues into what is not floor, so it
    // counts whatever its length.
    if (run > 0) contact[u] = start;
  }
  return contact;
}

std::vector<FloorContact> extractContacts(const cv::Mat1b& obstacleMask, const GroundModel& ground,
                                          double maxRange_m) {
  return extractContacts(obstacleMask, ground, maxRange_m, 1);
}

std::vector<FloorContact> extractContacts(const cv::Mat1b& mask, const GroundModel& ground,
                                          double maxRange_m, int minRun_px) {
  std::vector<FloorContact> contacts;
  extractContacts(mask, ground, maxRange_m, minRun_px, contacts);
  return contacts;
}

void extractContacts(const cv::Mat1b& mask, const GroundModel& ground, double maxRange_m, int minRun_px,
                     std::vector<FloorContact>& contacts, const cv::Mat1b* maskT) {
  contacts.clear();
  if (mask.empty() || mask.cols != ground.width() || mask.rows != ground.height()) return;
  const int W = mask.cols, H = mask.rows;
  const bool haveT = maskT && maskT->rows == W && maskT->cols == H;
  const std::vector<int> rows = haveT ? contactRowsPerColumnTransposed(*maskT, ground, minRun_px)
                                      : contactRowsPerColumn(mask, ground, minRun_px);
  const std::vector<int>& horizon = ground.horizonRow();
  contacts.reserve(W);
  for (int u = 0; u < W; ++u) {
    if (horizon[u] >= H) continue;
    FloorContact c;
    c.column = u;
    c.nearest = ground.floorAtPixel(u, H - 1);
    if (c.nearest.range_m() > maxRange_m) continue;  // nothing of this column lies within range
    if (rows[u] >= 0) {
      const FloorPoint p = ground.floorAtPixel(u, rows[u]);
      if (p.range_m() <= maxRange_m) {
        c.row = rows[u];
        c.point = p;
        c.hit = true;
        contacts.push_back(c);
        continue;
      }
    }
    // Free up to the maximum range: the highest row still within it (range
    // grows toward the horizon), binary search.
    int lo = H - 1, hi = horizon[u];  // range(lo) <= max; find the smallest row with range <= max
    while (hi < lo) {
      const int mid = (lo + hi) / 2;
      if (ground.floorAtPixel(u, mid).range_m() <= maxRange_m) lo = mid;
      else hi = mid + 1;
    }
    const FloorPoint p = ground.floorAtPixel(u, lo);
    const double b = p.bearing_rad();
    c.row = lo;
    c.point = {maxRange_m * std::cos(b), maxRange_m * std::sin(b)};
    c.hit = false;
    contacts.push_back(c);
  }
}

}  // namespace sightline
