// Scanline flood fill over a binary mask (the connected-floor check).
#include <cstring>

#include "sightline/perception/segmenter.hpp"

namespace sightline {

int floodFill4(const cv::Mat1b& passable, const cv::Mat1b& seeds, const cv::Rect& seedBox, cv::Mat1b& reached,
               std::vector<FillSpan>& stack) {
  CV_Assert(seeds.size() == passable.size());
  const int W = passable.cols, H = passable.rows;
  reached.create(passable.size());
  reached.setTo(0);
  stack.clear();
  int count = 0;
  // Fills the whole run of passable, unreached pixels through (x, y) and queues it.
  const auto fillRun = [&](int y, int x) {
    const uchar* p = passable.ptr<uchar>(y);
    uchar* r = reached.ptr<uchar>(y);
    int a = x, b = x;
    while (a > 0 && p[a - 1] && !r[a - 1]) --a;
    while (b + 1 < W && p[b + 1] && !r[b + 1]) ++b;
    std::memset(r + a, 255, static_cast<size_t>(b - a + 1));
    count += b - a + 1;
    stack.push_back({y, a, b});
    return b;
  };
  const cv::Rect box = seedBox & cv::Rect(0, 0, W, H);
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uchar* p = passable.ptr<uchar>(y);
    const uchar* s = seeds.ptr<uchar>(y);
    const uchar* r = reached.ptr<uchar>(y);
    for (int x = box.x; x < box.x + box.width; ++x)
      if (p[x] && s[x] && !r[x]) x = fillRun(y, x);
  }
  while (!stack.empty()) {
    const FillSpan sp = stack.back();
    stack.pop_back();
    for (const int ny : {sp.y - 1, sp.y + 1}) {
      if (ny < 0 || ny >= H) continue;
      const uchar* p = passable.ptr<uchar>(ny);
      const uchar* r = reached.ptr<uchar>(ny);
      for (int x = sp.x0; x <= sp.x1; ++x)
        if (p[x] && !r[x]) x = fillRun(ny, x);
    }
  }
  return count;
}

}  // namespace sightline
