// The run filters and the flood fill find run ends a word at a time; here
// they are checked against plain byte-at-a-time loops on random masks with
// runs of every length, at sizes that are not multiples of 16 or 64.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "sightline/perception/mask_kernels.hpp"
#include "sightline/perception/segmenter.hpp"

using namespace sightline;

namespace {

// Runs of random lengths (1 .. 80) alternating with gaps, per row.
cv::Mat1b runs(cv::Size s, cv::RNG& rng) {
  cv::Mat1b m(s, uchar(0));
  for (int v = 0; v < s.height; ++v) {
    bool on = rng.uniform(0, 2) == 1;
    for (int u = 0; u < s.width;) {
      const int len = rng.uniform(0, 4) == 0 ? rng.uniform(1, 81) : rng.uniform(1, 6);
      if (on) m.row(v).colRange(u, std::min(s.width, u + len)).setTo(rng.uniform(0, 2) ? 255 : 7);
      u += len;
      on = !on;
    }
  }
  return m;
}

int plainNarrow(cv::Mat1b& mask, const std::vector<float>& need) {
  int cleared = 0;
  for (int v = 0; v < mask.rows; ++v) {
    if (need[v] <= 1.0f) continue;
    for (int u = 0; u < mask.cols;) {
      if (!mask(v, u)) {
        ++u;
        continue;
      }
      const int start = u;
      while (u < mask.cols && mask(v, u)) ++u;
      if (start > 0 && u < mask.cols && static_cast<float>(u - start) < need[v]) {
        mask.row(v).colRange(start, u).setTo(0);
        cleared += u - start;
      }
    }
  }
  return cleared;
}

int plainFlatT(cv::Mat1b& t, const std::vector<int>& horizon, const std::vector<float>& raised) {
  const int H = t.cols;
  int cleared = 0;
  for (int u = 0; u < t.rows; ++u) {
    for (int v = H - 1; v >= horizon[u];) {
      if (!t(u, v)) {
        --v;
        continue;
      }
      const int bottom = v;
      while (v >= horizon[u] && t(u, v)) --v;
      if (v < horizon[u]) break;
      const float need = raised[static_cast<size_t>(u) * H + bottom];
      if (std::isnan(need) || static_cast<float>(v + 1) > need + 0.5f) {
        t.row(u).colRange(v + 1, bottom + 1).setTo(0);
        cleared += bottom - v;
      }
    }
  }
  return cleared;
}

}  // namespace

TEST(RunScans, narrowRuns_equalThePlainLoop_andKeepTheTransposeInStep) {
  cv::RNG rng(21);
  for (const cv::Size s : {cv::Size(640, 480), cv::Size(65, 9), cv::Size(130, 31), cv::Size(5, 3), cv::Size(64, 64)}) {
    const cv::Mat1b m = runs(s, rng);
    std::vector<float> need(static_cast<size_t>(s.height));
    for (auto& n : need) n = rng.uniform(0.0f, 12.0f);
    cv::Mat1b mine = m.clone(), want = m.clone(), t;
    cv::transpose(m, t);
    const int n = removeNarrowRuns(mine, need, &t);
    EXPECT_EQ(n, plainNarrow(want, need)) << s;
    EXPECT_EQ(cv::norm(mine, want, cv::NORM_INF), 0) << s;
    cv::Mat1b back;
    cv::transpose(t, back);
    EXPECT_EQ(cv::norm(back, want, cv::NORM_INF), 0) << s;
    if (s.area() > 1000) {
      EXPECT_GT(n, 0) << s;
    }
  }
}

TEST(RunScans, flatRunsTransposed_equalThePlainLoop) {
  cv::RNG rng(22);
  for (const cv::Size s : {cv::Size(480, 640), cv::Size(9, 65), cv::Size(31, 130), cv::Size(3, 5), cv::Size(64, 128)}) {
    const cv::Mat1b t = runs(s, rng);  // rows are image columns
    std::vector<int> horizon(static_cast<size_t>(s.height));
    for (auto& h : horizon) h = rng.uniform(0, 8) == 0 ? s.width : rng.uniform(0, std::max(1, s.width / 3));
    std::vector<float> raised(static_cast<size_t>(s.area()));
    for (auto& r : raised) r = rng.uniform(0, 10) == 0 ? NAN : rng.uniform(-5.0f, static_cast<float>(s.width));
    cv::Mat1b mine = t.clone(), want = t.clone();
    const int n = removeFlatRunsTransposed(mine, horizon, raised);
    EXPECT_EQ(n, plainFlatT(want, horizon, raised)) << s;
    EXPECT_EQ(cv::norm(mine, want, cv::NORM_INF), 0) << s;
    // The mirrored form clears the same and keeps the untransposed mask in step.
    cv::Mat1b mirroredT = t.clone(), plain, wantPlain;
    cv::transpose(t, plain);
    EXPECT_EQ(removeFlatRunsMirrored(mirroredT, horizon, raised, &plain), n) << s;
    EXPECT_EQ(cv::norm(mirroredT, want, cv::NORM_INF), 0) << s;
    cv::transpose(want, wantPlain);
    EXPECT_EQ(cv::norm(plain, wantPlain, cv::NORM_INF), 0) << s;
    if (s.area() > 1000) {
      EXPECT_GT(n, 0) << s;
    }
  }
}

// The fill reaches the same pixels whether passable is noise or long runs,
// at widths around the 64-bit word size, and its count is what it marked.
TEST(RunScans, floodFill_onLongRuns_reachesWhatLabellingSays) {
  cv::RNG rng(23);
  for (const cv::Size s : {cv::Size(320, 240), cv::Size(63, 40), cv::Size(64, 40), cv::Size(65, 40), cv::Size(129, 7)}) {
    const cv::Mat1b pass = runs(s, rng);
    cv::Mat1b seeds(s, uchar(0));
    const cv::Rect box(s.width / 4, s.height - 3, s.width / 2, 3);
    seeds(box).setTo(255);
    cv::Mat1b reached;
    std::vector<FillSpan> stack;
    const int n = floodFill4(pass, seeds, box, reached, stack);
    cv::Mat labels;
    const int nl = cv::connectedComponents(pass != 0, labels, 4, CV_32S);
    std::vector<uchar> touches(static_cast<size_t>(nl), 0);
    for (int v = box.y; v < box.br().y; ++v)
      for (int u = box.x; u < box.br().x; ++u)
        if (pass(v, u)) touches[static_cast<size_t>(labels.at<int>(v, u))] = 1;
    int want = 0, wrong = 0;
    for (int v = 0; v < s.height; ++v)
      for (int u = 0; u < s.width; ++u) {
        const bool in = pass(v, u) && touches[static_cast<size_t>(labels.at<int>(v, u))];
        want += in;
        wrong += in != (reached(v, u) == 255);
      }
    EXPECT_EQ(wrong, 0) << s;
    EXPECT_EQ(n, want) << s;
    EXPECT_EQ(cv::countNonZero(reached), n) << s;
    EXPECT_GT(n, 0) << s;
  }
}
