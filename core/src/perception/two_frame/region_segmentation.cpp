#include "sightline/perception/two_frame/region_segmentation.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>

namespace sightline::two_frame {

int RegionSegmenter::find(int i) {
  while (parent_[static_cast<size_t>(i)] != i) {
    const size_t k = static_cast<size_t>(i);
    parent_[k] = parent_[static_cast<size_t>(parent_[k])];  // path halving
    i = parent_[k];
  }
  return i;
}

// Merges the regions with roots ra and rb if eq. 11 holds; returns the root.
// Eq. 11 without divisions: |sa/na - sb/nb| < E  <=>  16 |sa nb - sb na| < 16E na nb.
int RegionSegmenter::tryMerge(int ra, int rb, std::int64_t e16) {
  if (ra == rb) return ra;
  const std::int32_t* sa = &sum_[3 * static_cast<size_t>(ra)];
  const std::int32_t* sb = &sum_[3 * static_cast<size_t>(rb)];
  const std::int64_t na = n_[static_cast<size_t>(ra)], nb = n_[static_cast<size_t>(rb)];
  const std::int64_t lim = e16 * na * nb;
  for (int c = 0; c < 3; ++c) {
    const std::int64_t d = static_cast<std::int64_t>(sa[c]) * nb - static_cast<std::int64_t>(sb[c]) * na;
    if (16 * (d < 0 ? -d : d) >= lim) return rb;  // eq. 11 fails
  }
  if (na < nb) std::swap(ra, rb);
  parent_[static_cast<size_t>(rb)] = ra;
  n_[static_cast<size_t>(ra)] = static_cast<int>(na + nb);
  std::int32_t* d = &sum_[3 * static_cast<size_t>(ra)];
  const std::int32_t* s = &sum_[3 * static_cast<size_t>(rb)];
  d[0] += s[0];
  d[1] += s[1];
  d[2] += s[2];
  return ra;
}

// First scan (seed 002 sec. III-C steps 1-3): each pixel is a region; merge
// it with the region of its left and upper neighbour when eq. 11 holds.
void RegionSegmenter::mergeScan(const cv::Mat& bgr, double E) {
  const int w = bgr.cols, h = bgr.rows;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  parent_.resize(n);
  n_.assign(n, 1);
  sum_.resize(3 * n);
  const std::int64_t e16 = std::llround(E * 16.0);
  for (int v = 0; v < h; ++v) {
    const uchar* row = bgr.ptr<uchar>(v);
    int leftRoot = -1;  // root of the left neighbour's region
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u;
      parent_[static_cast<size_t>(i)] = i;
      std::int32_t* s = &sum_[3 * static_cast<size_t>(i)];
      s[0] = row[3 * u];
      s[1] = row[3 * u + 1];
      s[2] = row[3 * u + 2];
      int root = i;
      if (leftRoot >= 0) root = tryMerge(find(leftRoot), root, e16);
      if (v > 0) root = tryMerge(find(i - w), root, e16);
      leftRoot = find(root);
    }
  }
}

// Border pixels: a 4-neighbour has another label.
void RegionSegmenter::markBorders(Segmentation& out) {
  const int w = out.labels.cols, h = out.labels.rows;
  for (int v = 0; v < h; ++v) {
    const int* lab = out.labels.ptr<int>(v);
    const int* up = v > 0 ? out.labels.ptr<int>(v - 1) : nullptr;
    const int* dn = v + 1 < h ? out.labels.ptr<int>(v + 1) : nullptr;
    uchar* b = out.border.ptr<uchar>(v);
    for (int u = 0; u < w; ++u) {
      const int l = lab[u];
      const bool edge = (u > 0 && lab[u - 1] != l) || (u + 1 < w && lab[u + 1] != l) || (up && up[u] != l) ||
                        (dn && dn[u] != l);
      b[u] = edge ? 255 : 0;
      if (edge) ++out.borderCount[static_cast<size_t>(l)];
    }
  }
}

void RegionSegmenter::segment(const cv::Mat& bgr, double E, Segmentation& out) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("RegionSegmenter::segment: needs an 8-bit BGR image");
  const int w = bgr.cols, h = bgr.rows;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  mergeScan(bgr, E);
  // Second scan (step 4): compact labels, region means, border pixels.
  out.labels.create(h, w);
  out.border.create(h, w);
  compact_.assign(n, -1);
  out.meanBgr.clear();
  out.area.clear();
  out.borderCount.clear();
  int count = 0;
  for (int v = 0; v < h; ++v) {
    int* lab = out.labels.ptr<int>(v);
    for (int u = 0; u < w; ++u) {
      const int r = find(v * w + u);
      int& c = compact_[static_cast<size_t>(r)];
      if (c < 0) {
        c = count++;
        const float inv = 1.0f / static_cast<float>(n_[static_cast<size_t>(r)]);
        const std::int32_t* s = &sum_[3 * static_cast<size_t>(r)];
        out.meanBgr.emplace_back(static_cast<float>(s[0]) * inv, static_cast<float>(s[1]) * inv,
                                 static_cast<float>(s[2]) * inv);
        out.area.push_back(n_[static_cast<size_t>(r)]);
        out.borderCount.push_back(0);
      }
      lab[u] = c;
    }
  }
  out.count = count;
  markBorders(out);
}

}  // namespace sightline::two_frame
