// Scanline flood fill over a binary mask (the connected-floor check).
#include <cstring>

#include "row_bits.hpp"
#include "sightline/perception/segmenter.hpp"

namespace sightline {

int floodFill4(const cv::Mat1b& passable, const cv::Mat1b& seeds, const cv::Rect& seedBox, cv::Mat1b& reached,
               std::vector<FillSpan>& stack) {
  CV_Assert(seeds.size() == passable.size());
  const int W = passable.cols, H = passable.rows;
  reached.create(passable.size());
  reached.setTo(0);
  stack.clear();
  // Per row, passable and reached as bits: the ends of a run and the next open
  // pixel of a neighbour row are found a word at a time. `open` = passable and
  // not yet reached, for the row being scanned.
  const int words = detail::bitWords(W);
  thread_local std::vector<std::uint64_t> pass, done, open;
  pass.resize(static_cast<size_t>(words) * H);
  done.assign(static_cast<size_t>(words) * H, 0);
  open.resize(static_cast<size_t>(words));
  for (int y = 0; y < H; ++y) detail::nonzeroBits(passable.ptr<uchar>(y), W, pass.data() + static_cast<size_t>(y) * words);
  const auto openRow = [&](int y) {
    const std::uint64_t* p = pass.data() + static_cast<size_t>(y) * words;
    const std::uint64_t* d = done.data() + static_cast<size_t>(y) * words;
    for (int w = 0; w < words; ++w) open[w] = p[w] & ~d[w];
  };
  int count = 0;
  // Fills the whole run of passable, unreached pixels through (x, y) of the row
  // in `open` and queues it; returns the run's last pixel.
  const auto fillRun = [&](int y, int x) {
    const int a = detail::prevBit(open.data(), x, false) + 1;
    const int b = detail::nextBit(open.data(), W, x, false) - 1;
    std::memset(reached.ptr<uchar>(y) + a, 255, static_cast<size_t>(b - a + 1));
    detail::setBits(done.data() + static_cast<size_t>(y) * words, a, b);
    detail::clearBits(open.data(), a, b);
    count += b - a + 1;
    stack.push_back({y, a, b});
    return b;
  };
  // The seeds a word at a time too: per row of the box, the seed pixels that
  // are open; each fills its run, and the scan goes on past the run's end.
  const cv::Rect box = seedBox & cv::Rect(0, 0, W, H);
  thread_local std::vector<std::uint64_t> seed;
  seed.resize(static_cast<size_t>(words));
  for (int y = box.y; y < box.y + box.height; ++y) {
    detail::nonzeroBits(seeds.ptr<uchar>(y), W, seed.data());
    openRow(y);
    for (int w = 0; w < words; ++w) seed[w] &= open[w];
    for (int x = box.x;;) {
      x = detail::nextBit(seed.data(), box.x + box.width, x, true);
      if (x >= box.x + box.width) break;
      x = fillRun(y, x) + 1;
    }
  }
  while (!stack.empty()) {
    const FillSpan sp = stack.back();
    stack.pop_back();
    for (const int ny : {sp.y - 1, sp.y + 1}) {
      if (ny < 0 || ny >= H) continue;
      openRow(ny);
      for (int x = sp.x0;;) {
        x = detail::nextBit(open.data(), sp.x1 + 1, x, true);
        if (x > sp.x1) break;
        x = fillRun(ny, x) + 1;
      }
    }
  }
  return count;
}

}  // namespace sightline
