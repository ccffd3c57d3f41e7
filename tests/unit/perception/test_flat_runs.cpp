#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "sightline/perception/segmenter.hpp"

using namespace sightline;

namespace {
CameraModel cam() { return CameraModel::withFov(320, 240, 70, Mount{0.2, 25, 0, 0, 0, 0}); }
int rowOf(const AnalyticGroundModel& g, double x_m, double z_m = 0) {
  return static_cast<int>(std::lround(g.camera().projectRobot({x_m, 0.0, z_m})->y()));
}
}  // namespace

TEST(FlatRuns, floorStripIsCleared_standingBlockIsKept) {
  AnalyticGroundModel g(cam());
  const auto table = raisedRowTable(g, 0.01);
  cv::Mat1b mask(g.height(), g.width(), uchar(0));
  // A 1 cm wide strip lying on the floor 0.8 m ahead (like tile grout), in columns 0..99.
  const int stripNear = rowOf(g, 0.80), stripFar = rowOf(g, 0.81);
  mask(cv::Rect(0, stripFar, 100, stripNear - stripFar + 1)).setTo(255);
  // A 5 cm tall box face standing at 0.8 m, in columns 200..259.
  const int boxTop = rowOf(g, 0.80, 0.05);
  mask(cv::Rect(200, boxTop, 60, stripNear - boxTop + 1)).setTo(255);
  const int cleared = removeFlatRuns(mask, g, table);
  EXPECT_GT(cleared, 0);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(0, 0, 100, g.height()))), 0);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(200, boxTop, 60, stripNear - boxTop + 1))), 60 * (stripNear - boxTop + 1));
}

TEST(FlatRuns, runReachingTheHorizonIsKept_evenIfShort) {
  AnalyticGroundModel g(cam());
  const auto table = raisedRowTable(g, 0.05);
  cv::Mat1b mask(g.height(), g.width(), uchar(0));
  const int h = g.horizonRow()[160];
  ASSERT_LT(h, g.height());
  mask(cv::Rect(150, h, 20, 3)).setTo(255);  // three rows just below the horizon
  removeFlatRuns(mask, g, table);
  EXPECT_EQ(cv::countNonZero(mask), 60);
}

TEST(FlatRuns, segmenterParameter_removesGroutButKeepsObstacle) {
  AnalyticGroundModel g(cam());
  ObstacleSegmenter seg;
  ParamTable t(perceptionParams());
  ParamValues p(&t);
  ASSERT_EQ(p.set("temporal.enabled", 0), "");
  ASSERT_EQ(p.set("contacts.min_run_px", 1), "");
  Frame f;
  f.image = cv::Mat(g.height(), g.width(), CV_8UC3, cv::Scalar(170, 170, 170));
  // Dark grout line across the floor at 1.0 m (4 cm wide), a red box standing at 1.5 m.
  const int gNear = rowOf(g, 1.0), gFar = rowOf(g, 1.04);
  f.image(cv::Rect(0, gFar, g.width(), gNear - gFar + 1)).setTo(cv::Scalar(90, 90, 90));
  const int bBase = rowOf(g, 1.5), bTop = rowOf(g, 1.5, 0.2);
  f.image(cv::Rect(140, bTop, 40, bBase - bTop + 1)).setTo(cv::Scalar(20, 20, 200));
  SegmentationResult off, on;
  ASSERT_EQ(p.set("fusion.min_height_m", 0.0), "");
  seg.process(f, g, p, off);
  ObstacleSegmenter seg2;
  ASSERT_EQ(p.set("fusion.min_height_m", 0.03), "");
  seg2.process(f, g, p, on);
  auto rangeAt = [](const SegmentationResult& r, int col) {
    for (const auto& c : r.contacts)
      if (c.column == col && c.hit) return c.range_m();
    return -1.0;
  };
  // Without the filter the grout line is the nearest "obstacle"; with it, the box is.
  EXPECT_NEAR(rangeAt(off, 160), 1.0, 0.05);
  EXPECT_NEAR(rangeAt(on, 160), 1.5, 0.05);
  EXPECT_LT(rangeAt(on, 40), 0);  // no obstacle at all in a column with only grout
}

TEST(NarrowRuns, lineTowardHorizonIsCleared_wideObstacleAndBorderRunsKept) {
  AnalyticGroundModel g(cam());
  const auto need = minWidthTable(g, 0.02);
  const int v = g.height() - 20;  // a row near the bottom: about 0.4 m away
  ASSERT_GT(need[v], 3.0f);
  cv::Mat1b mask(g.height(), g.width(), uchar(0));
  mask(cv::Rect(100, v, 2, 1)).setTo(255);                                        // 2 px: a grout line
  mask(cv::Rect(200, v, static_cast<int>(need[v]) + 4, 1)).setTo(255);           // wider than 2 cm
  mask(cv::Rect(0, v, 2, 1)).setTo(255);                                          // touches the image border
  const int cleared = removeNarrowRuns(mask, need);
  EXPECT_EQ(cleared, 2);
  EXPECT_EQ(mask(v, 100), 0);
  EXPECT_EQ(mask(v, 201), 255);
  EXPECT_EQ(mask(v, 0), 255);
  // The farther the row, the fewer pixels the same width spans.
  const int far = g.horizonRow()[g.width() / 2] + 5;
  EXPECT_LT(need[far], need[v]);
}

// A floor line crossing the view at a slant (tile grout seen obliquely) is
// wide along the image row but thin up its column: the row-run test alone keeps
// it, the stroke width from both runs (with the depth table) clears it, while
// a thin post standing on the floor (a 2.5 cm chair leg) keeps every pixel.
TEST(NarrowRuns, slantedFloorLineIsCleared_byItsStrokeWidth_thinPostKept) {
  AnalyticGroundModel g(cam());
  const auto need = minWidthTable(g, 0.015), depth = minDepthTable(g, 0.015);
  auto px = [&](double x, double y, double z) {
    const auto p = g.camera().projectRobot({x, y, z});
    return cv::Point(static_cast<int>(std::lround(p->x())), static_cast<int>(std::lround(p->y())));
  };
  cv::Mat1b line(g.height(), g.width(), uchar(0)), post = line.clone();
  // A 6 mm wide line on the floor from (0.3, -0.15) to (0.36, 0.15), 79 deg off
  // the heading, near the robot where 1.5 cm of floor depth spans 4-5 rows
  // (drawn, it is 3-4 rows thick: the rasterised edges add about a pixel).
  const double len = std::hypot(0.06, 0.3), nx = -0.3 / len * 0.003, ny = 0.06 / len * 0.003;
  const std::vector<cv::Point> strip{px(0.3 + nx, -0.15 + ny, 0), px(0.36 + nx, 0.15 + ny, 0),
                                     px(0.36 - nx, 0.15 - ny, 0), px(0.3 - nx, -0.15 - ny, 0)};
  cv::fillConvexPoly(line, strip, 255);
  // A 2.5 cm wide post 0.35 m ahead, 30 cm tall.
  const std::vector<cv::Point> leg{px(0.35, -0.0125, 0), px(0.35, 0.0125, 0), px(0.35, 0.0125, 0.3),
                                   px(0.35, -0.0125, 0.3)};
  cv::fillConvexPoly(post, leg, 255);
  const int linePx = cv::countNonZero(line), postPx = cv::countNonZero(post);
  ASSERT_GT(linePx, 100);
  cv::Mat1b rowOnly = line.clone();
  removeNarrowRuns(rowOnly, need);
  EXPECT_GT(cv::countNonZero(rowOnly), linePx / 2);  // the row-run test keeps most of the line
  cv::Mat1b lineT;
  transposeMask(line, lineT);
  removeNarrowRuns(line, need, &lineT, &depth);
  EXPECT_LT(cv::countNonZero(line), linePx / 10);
  cv::Mat1b back;
  cv::transpose(lineT, back);
  EXPECT_EQ(cv::countNonZero(back != line), 0);  // the transposed copy kept in step
  removeNarrowRuns(post, need, nullptr, &depth);
  EXPECT_EQ(cv::countNonZero(post), postPx);
}

// The segmenter keeps one transposed mask for the flat- and narrow-run filters
// and the contact scan: each filter must give the same pixels as on the plain
// mask, and the narrow-run filter must keep the transposed copy in step.
TEST(RunFilters, transposedMaskGivesTheSameResult) {
  AnalyticGroundModel g(cam());
  cv::Mat1b mask(g.height(), g.width());
  cv::RNG rng(7);
  rng.fill(mask, cv::RNG::UNIFORM, 0, 2);
  mask *= 255;
  // Wide blocks too, so that some runs are long enough to survive the filters.
  mask(cv::Rect(40, g.height() - 60, 80, 60)).setTo(255);
  mask(cv::Rect(180, g.horizonRow()[180], 50, 40)).setTo(255);
  const auto raised = raisedRowTable(g, 0.01);
  const auto need = minWidthTable(g, 0.02);

  cv::Mat1b plain = mask.clone(), t;
  cv::transpose(mask, t);
  const int flatPlain = removeFlatRuns(plain, g, raised);
  const int flatT = removeFlatRunsTransposed(t, g, raised);
  EXPECT_GT(flatPlain, 0);
  EXPECT_EQ(flatT, flatPlain);
  cv::Mat1b back;
  cv::transpose(t, back);
  EXPECT_EQ(cv::countNonZero(back != plain), 0);

  const int narrowPlain = removeNarrowRuns(plain, need);
  const int narrowT = removeNarrowRuns(back, need, &t);
  EXPECT_GT(narrowPlain, 0);
  EXPECT_EQ(narrowT, narrowPlain);
  cv::Mat1b tt;
  cv::transpose(back, tt);
  EXPECT_EQ(cv::countNonZero(tt != t), 0);

  EXPECT_EQ(contactRowsPerColumnTransposed(t, g, 3), contactRowsPerColumn(plain, g, 3));
  std::vector<FloorContact> a, b;
  extractContacts(plain, g, 3.0, 3, a);
  extractContacts(plain, g, 3.0, 3, b, &t);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].row, b[i].row);
}

// The masks' own transpose (16 x 16 SIMD blocks) equals OpenCV's, on sizes
// with and without whole blocks.
TEST(TransposeMask, equalsCvTransposeOnEverySize) {
  cv::RNG rng(3);
  for (const cv::Size s : {cv::Size(640, 480), cv::Size(16, 16), cv::Size(37, 53), cv::Size(1, 1), cv::Size(300, 17),
                           cv::Size(15, 33)}) {
    cv::Mat1b m(s);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    cv::Mat1b mine, theirs;
    sightline::transposeMask(m, mine);
    cv::transpose(m, theirs);
    ASSERT_EQ(mine.size(), theirs.size());
    EXPECT_EQ(cv::norm(mine, theirs, cv::NORM_INF), 0) << s;
  }
  cv::Mat1b roi = cv::Mat1b(40, 40, uchar(0))(cv::Rect(3, 5, 20, 18));  // a view with a stride
  roi(2, 7) = 9;
  cv::Mat1b t;
  sightline::transposeMask(roi, t);
  EXPECT_EQ(t(7, 2), 9);
  EXPECT_EQ(cv::countNonZero(t), 1);
}

// The flood fill reaches exactly the components that labelling says touch a
// seed, on random masks (many small components) and thin nested rings.
TEST(FloodFill4, reachesExactlyTheComponentsThatTouchASeed) {
  cv::RNG rng(11);
  for (int trial = 0; trial < 8; ++trial) {
    cv::Mat1b pass(60 + trial, 80 - trial);
    rng.fill(pass, cv::RNG::UNIFORM, 0, 2);
    pass *= 255;
    if (trial == 7) {  // nested rectangle outlines: thin rings, two of them in the seed band
      pass.setTo(0);
      for (int k = 0; k < 14; k += 2) cv::rectangle(pass, cv::Rect(2 * k, 2 * k, pass.cols - 4 * k, pass.rows - 4 * k), 255, 1);
    }
    cv::Mat1b seeds = cv::Mat1b::zeros(pass.size());
    const cv::Rect box(0, pass.rows - 5, pass.cols, 5);
    seeds(box).setTo(255);
    cv::Mat1b reached;
    std::vector<sightline::FillSpan> stack;
    const int n = sightline::floodFill4(pass, seeds, box, reached, stack);
    cv::Mat labels;
    const int nl = cv::connectedComponents(pass, labels, 4, CV_32S);
    std::vector<uchar> touches(static_cast<size_t>(nl), 0);
    for (int v = box.y; v < box.y + box.height; ++v)
      for (int u = 0; u < pass.cols; ++u)
        if (pass(v, u)) touches[static_cast<size_t>(labels.at<int>(v, u))] = 1;
    int want = 0, wrong = 0;
    for (int v = 0; v < pass.rows; ++v)
      for (int u = 0; u < pass.cols; ++u) {
        const bool in = pass(v, u) && touches[static_cast<size_t>(labels.at<int>(v, u))];
        want += in;
        wrong += in != (reached(v, u) != 0);
      }
    EXPECT_EQ(wrong, 0) << "trial " << trial;
    EXPECT_EQ(n, want);
    EXPECT_GT(n, 0);
  }
}
