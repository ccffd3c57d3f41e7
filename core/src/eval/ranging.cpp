// Clarke's ranging experiment (seed 003 sec. 9.1) reproduced in the simulator.
#include "sightline/eval/ranging.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "sightline/perception/segmenter.hpp"
#include "sightline/pipeline/pipeline.hpp"
#include "sightline/sim/simulation.hpp"

namespace sightline {
namespace {

// Parameters read here (checked against the table by a test).
const DoubleParam kContactsMaxRangeM{"contacts.max_range_m"};
const IntParam kContactsMinRunPx{"contacts.min_run_px"};

constexpr double kDeg = M_PI / 180.0;
}

ColumnSpan ballColumnSpan(const CameraModel& cam, const sim::Ball& ball, const Pose2D& pose) {
  // Ball centre in the robot frame.
  const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
  const double dx = ball.centre.x() - pose.x_m, dy = ball.centre.y() - pose.y_m;
  const Eigen::Vector3d centre(c * dx + s * dy, -s * dx + c * dy, ball.radius_m);
  ColumnSpan span;
  int lo = cam.width, hi = -1;
  // Sample the sphere's surface; its projection's column extent is the span.
  for (int i = 0; i <= 12; ++i) {
    const double el = (-90.0 + 15.0 * i) * kDeg;
    for (int j = 0; j < 24; ++j) {
      const double az = 15.0 * j * kDeg;
      const Eigen::Vector3d p =
          centre + ball.radius_m * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                                   std::sin(el));
      const auto px = cam.projectRobot(p);
      if (!px || px->y() < 0 || px->y() >= cam.height) continue;
      const int u = static_cast<int>(std::lround(px->x()));
      if (u < 0 || u >= cam.width) continue;
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
  }
  if (hi >= lo) {
    span.u0 = lo;
    span.u1 = hi;
    span.inView = true;
  }
  return span;
}

double perceivedDistance(const std::vector<FloorContact>& contacts, const CameraModel& cam, const ColumnSpan& span) {
  if (!span.inView) return NAN;
  double best = NAN;
  for (const auto& ct : contacts) {
    if (!ct.hit || ct.column < span.u0 || ct.column > span.u1) continue;
    const double d = std::hypot(ct.point.x_m - cam.mount.x_m, ct.point.y_m - cam.mount.y_m);
    if (!(d >= best)) best = d;  // also replaces NaN
  }
  return best;
}

std::vector<double> clarkeRangingDistances() {
  std::vector<double> d;
  for (int mm = 500; mm >= 100; mm -= 50) d.push_back(mm / 1000.0);
  return d;
}

double RangingResult::overallMeanRelError(size_t m) const {
  double s = 0;
  int n = 0;
  if (m >= meanRelError.size()) return NAN;
  for (double e : meanRelError[m])
    if (std::isfinite(e)) {
      s += e;
      ++n;
    }
  return n ? s / n : NAN;
}

RangingResult runRangingExperiment(const std::vector<RangingMethod>& methods, const std::vector<double>& distances,
                                   int framesPerPosition, const std::function<void(int, int)>& progress) {
  RangingResult r;
  r.distances_m = distances;
  r.framesPerPosition = std::max(1, framesPerPosition);
  for (const auto& m : methods) r.methods.push_back(m.name);
  r.perceived_m.assign(methods.size(), std::vector<std::vector<double>>(distances.size()));
  r.meanRelError.assign(methods.size(), std::vector<double>(distances.size(), NAN));
  r.missed.assign(methods.size(), std::vector<int>(distances.size(), 0));
  for (size_t di = 0; di < distances.size(); ++di) {
    const sim::Scenario sc = sim::rangingScenario(distances[di]);
    if (r.bearings_deg.empty())
      for (const auto& b : sc.world.balls)
        r.bearings_deg.push_back(
            std::atan2(b.centre.y() - sc.camera.mount.y_m, b.centre.x() - sc.camera.mount.x_m) / kDeg);
    std::vector<ColumnSpan> spans;
    for (const auto& b : sc.world.balls) spans.push_back(ballColumnSpan(sc.camera, b, sc.start));
    // The robot stands still: every frame is the same view with new sensor noise.
    sim::Simulation simulation(sc, 1000 + di);
    std::vector<Frame> frames;
    std::vector<cv::Mat1b> labels;
    for (int k = 0; k < r.framesPerPosition; ++k) {
      sim::RenderOutput gt;
      frames.push_back(simulation.renderFrame(&gt));
      labels.push_back(gt.label.clone());
    }
    for (size_t mi = 0; mi < methods.size(); ++mi) {
      std::vector<double> sum(spans.size(), 0.0);
      std::vector<int> count(spans.size(), 0);
      Pipeline pipeline(sc.camera);
      for (int k = 0; k < r.framesPerPosition; ++k) {
        std::vector<FloorContact> contacts;
        if (methods[mi].groundTruth) {
          contacts = extractContacts(labels[k], pipeline.ground(), methods[mi].params.get(kContactsMaxRangeM),
                                     methods[mi].params.get(kContactsMinRunPx));
        } else {
          const FrameResultPtr res = pipeline.process(frames[k], methods[mi].params);
          if (!res) continue;
          contacts = res->seg.contacts;
        }
        for (size_t b = 0; b < spans.size(); ++b) {
          const double d = perceivedDistance(contacts, sc.camera, spans[b]);
          if (std::isfinite(d)) {
            sum[b] += d;
            ++count[b];
          }
        }
      }
      auto& row = r.perceived_m[mi][di];
      double es = 0;
      int en = 0;
      for (size_t b = 0; b < spans.size(); ++b) {
        row.push_back(count[b] ? sum[b] / count[b] : NAN);
        if (count[b]) {
          es += std::abs(row.back() - distances[di]) / distances[di];
          ++en;
        } else {
          ++r.missed[mi][di];
        }
      }
      r.meanRelError[mi][di] = en ? es / en : NAN;
    }
    if (progress) progress(static_cast<int>(di + 1), static_cast<int>(distances.size()));
  }
  return r;
}

// ---- plotting --------------------------------------------------------------
namespace {

struct Axes {
  cv::Rect area;  // plot area in the image
  double x0, x1, y0, y1;
  cv::Point map(double x, double y) const {
    const double fx = (x - x0) / (x1 - x0), fy = (y - y0) / (y1 - y0);
    return {area.x + static_cast<int>(std::lround(fx * area.width)),
            area.y + area.height - static_cast<int>(std::lround(fy * area.height))};
  }
};

const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

void text(cv::Mat& img, const std::string& s, cv::Point p, double scale, const cv::Scalar& c, int align = 0,
          int thick = 1) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, thick, &base);
  if (align == 1) p.x -= sz.width / 2;
  if (align == 2) p.x -= sz.width;
  cv::putText(img, s, p, kFont, scale, c, thick, cv::LINE_AA);
}

void drawAxes(cv::Mat& img, const Axes& ax, double xStep, double yStep, const std::string& xLabel,
              const std::string& yLabel, const std::string& title) {
  char buf[32];
  for (double x = ax.x0; x <= ax.x1 + 1e-9; x += xStep) {
    const cv::Point a = ax.map(x, ax.y0), b = ax.map(x, ax.y1);
    cv::line(img, a, b, kGrid, 1);
    cv::line(img, a, a + cv::Point(0, 5), kInk, 1);
    std::snprintf(buf, sizeof buf, "%.0f", x);
    text(img, buf, a + cv::Point(0, 22), 0.45, kInk, 1);
  }
  for (double y = ax.y0; y <= ax.y1 + 1e-9; y += yStep) {
    const cv::Point a = ax.map(ax.x0, y), b = ax.map(ax.x1, y);
    cv::line(img, a, b, kGrid, 1);
    cv::line(img, a, a - cv::Point(5, 0), kInk, 1);
    std::snprintf(buf, sizeof buf, "%.0f", y);
    text(img, buf, a + cv::Point(-9, 5), 0.45, kInk, 2);
  }
  cv::rectangle(img, ax.area, kInk, 1);
  text(img, xLabel, {ax.area.x + ax.area.width / 2, ax.area.y + ax.area.height + 48}, 0.55, kInk, 1);
  // Vertical y label: draw on a patch and rotate.
  int base = 0;
  const cv::Size sz = cv::getTextSize(yLabel, kFont, 0.55, 1, &base);
  cv::Mat patch(sz.height + base + 6, sz.width + 6, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(patch, yLabel, {3, sz.height + 2}, kFont, 0.55, kInk, 1, cv::LINE_AA);
  cv::Mat rot;
  cv::rotate(patch, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int px = std::max(0, ax.area.x - 75), py = ax.area.y + ax.area.height / 2 - rot.rows / 2;
  if (py >= 0 && py + rot.rows <= img.rows && px + rot.cols <= img.cols) rot.copyTo(img(cv::Rect(px, py, rot.cols, rot.rows)));
  text(img, title, {ax.area.x + ax.area.width / 2, ax.area.y - 14}, 0.6, kInk, 1, 1);
}

void dashed(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& c, int thick) {
  const double len = cv::norm(b - a);
  const int n = std::max(1, static_cast<int>(len / 10));
  for (int i = 0; i < n; i += 2) {
    const cv::Point p = a + (b - a) * (double(i) / n), q = a + (b - a) * (double(std::min(i + 1, n)) / n);
    cv::line(img, p, q, c, thick, cv::LINE_AA);
  }
}

cv::Scalar methodColour(const std::string& name, size_t i) {
  if (name.find("colour") != std::string::npos) return {0, 120, 230};   // orange (BGR)
  if (name.find("edge") != std::string::npos) return {200, 90, 20};     // blue
  if (name.find("fused") != std::string::npos) return {40, 150, 40};    // green
  if (name.find("truth") != std::string::npos) return {120, 120, 120};  // grey
  static const cv::Scalar other[] = {{150, 40, 150}, {40, 40, 200}, {150, 150, 0}};
  return other[i % 3];
}

void marker(cv::Mat& img, cv::Point p, const cv::Scalar& c, size_t i) {
  switch (i % 4) {
    case 0: cv::circle(img, p, 5, c, cv::FILLED, cv::LINE_AA); break;
    case 1: cv::rectangle(img, p - cv::Point(4, 4), p + cv::Point(4, 4), c, cv::FILLED); break;
    case 2: {
      std::vector<cv::Point> t{p + cv::Point(0, -6), p + cv::Point(5, 4), p + cv::Point(-5, 4)};
      cv::fillConvexPoly(img, t, c, cv::LINE_AA);
      break;
    }
    default: cv::drawMarker(img, p, c, cv::MARKER_DIAMOND, 10, 2, cv::LINE_AA);
  }
}

}  // namespace

cv::Mat3b drawRangingPlot(const RangingResult& r) {
  const int W = 1200, H = 560;
  cv::Mat3b img(H, W, cv::Vec3b(255, 255, 255));
  const size_t M = r.methods.size();
  // Left: perceived vs actual (mm).
  double yMax = 600;
  for (const auto& m : r.perceived_m)
    for (const auto& d : m)
      for (double v : d)
        if (std::isfinite(v)) yMax = std::max(yMax, std::ceil(v * 1000 / 100.0) * 100);
  const Axes left{{95, 50, 440, 380}, 50, 550, 0, yMax};
  drawAxes(img, left, 50, 100, "Actual distance (mm)", "Perceived distance (mm)",
           "(a) Perceived vs actual (mean of 5 balls; bar = min..max)");
  dashed(img, left.map(50, 50), left.map(std::min(550.0, yMax), std::min(550.0, yMax)), {150, 150, 150}, 1);
  // Right: mean error % vs distance.
  double eMax = 40;
  for (const auto& m : r.meanRelError)
    for (double e : m)
      if (std::isfinite(e)) eMax = std::max(eMax, std::ceil(e * 100 / 10.0) * 10);
  const Axes right{{700, 50, 440, 380}, 50, 550, 0, eMax};
  drawAxes(img, right, 50, eMax > 100 ? 20 : 10, "Actual distance (mm)", "Mean distance error (%)",
           "(b) Mean error over the 5 balls");
  // Clarke's reported averages.
  const cv::Scalar cc = methodColour("colour", 0), ce = methodColour("edge", 1);
  dashed(img, right.map(50, 23), right.map(550, 23), cc, 1);
  dashed(img, right.map(50, 16), right.map(550, 16), ce, 1);
  text(img, "Clarke colour 23%", right.map(545, 23) + cv::Point(0, -5), 0.42, cc, 2);
  text(img, "Clarke edge 16%", right.map(545, 16) + cv::Point(0, 14), 0.42, ce, 2);

  for (size_t m = 0; m < M; ++m) {
    const cv::Scalar col = methodColour(r.methods[m], m);
    cv::Point prevL(-1, -1), prevR(-1, -1);
    for (size_t d = 0; d < r.distances_m.size(); ++d) {
      const double x = r.distances_m[d] * 1000;
      double s = 0, lo = 1e9, hi = -1e9;
      int n = 0;
      for (double v : r.perceived_m[m][d])
        if (std::isfinite(v)) {
          s += v * 1000;
          lo = std::min(lo, v * 1000);
          hi = std::max(hi, v * 1000);
          ++n;
        }
      // Offset methods a little in x so that their bars do not hide each other.
      const int off = static_cast<int>((m - (M - 1) / 2.0) * 5);
      if (n) {
        const cv::Point p = left.map(x, s / n) + cv::Point(off, 0);
        cv::line(img, left.map(x, lo) + cv::Point(off, 0), left.map(x, hi) + cv::Point(off, 0), col, 1, cv::LINE_AA);
        if (prevL.x >= 0) cv::line(img, prevL, p, col, 2, cv::LINE_AA);
        marker(img, p, col, m);
        prevL = p;
      } else {
        prevL = {-1, -1};
      }
      const double e = r.meanRelError[m][d];
      if (std::isfinite(e)) {
        const cv::Point p = right.map(x, e * 100);
        if (prevR.x >= 0) cv::line(img, prevR, p, col, 2, cv::LINE_AA);
        marker(img, p, col, m);
        prevR = p;
      } else {
        prevR = {-1, -1};
      }
    }
  }
  // Legend below the panels.
  int lx = 95;
  const int ly = H - 28;
  for (size_t m = 0; m < M; ++m) {
    const cv::Scalar col = methodColour(r.methods[m], m);
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s (avg %.0f%%)", r.methods[m].c_str(), 100 * r.overallMeanRelError(m));
    cv::line(img, {lx, ly - 5}, {lx + 30, ly - 5}, col, 2, cv::LINE_AA);
    marker(img, {lx + 15, ly - 5}, col, m);
    text(img, buf, {lx + 38, ly}, 0.5, kInk);
    int base = 0;
    lx += 38 + cv::getTextSize(buf, kFont, 0.5, 1, &base).width + 30;
  }
  return img;
}

}  // namespace sightline
