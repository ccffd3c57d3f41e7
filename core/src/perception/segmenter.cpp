// Runs the enabled detectors, fuses them (Clarke, seed 003, ch. 8, eq. 8.1)
// and extracts the per-column floor contacts.
#include "sightline/perception/segmenter.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "sightline/perception/detectors.hpp"

namespace sightline {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

struct ObstacleSegmenter::Impl {
  ColourDetector colour;
  EdgeDetector edge;
  TemporalDetector temporal;
  HistogramDetector histogram;
  LiDetector li;
  // name, detector, enable key, weight key
  struct Slot {
    Detector* det;
    std::string enableKey, weightKey;
  };
  std::vector<Slot> slots;

  cv::Mat1b gray, previousGray;
  Frame previous;
  bool havePrevious = false;
  cv::Mat bgr;  // converted input when the frame is not BGR
  // Per camera: where pixels see the floor.
  CameraModel camera;
  bool haveCamera = false;
  cv::Mat1b floorVisible, notFloor;
  std::vector<int> contactRows;  // scratch for column-median fusion
  // Per camera and height: where a raised floor point appears (flat-run filter).
  std::vector<float> raisedRow;
  double raisedHeight = -1;
  std::vector<float> minWidthPx;
  double minWidth = -1;

  Impl() {
    slots = {{&colour, "colour.enabled", "fusion.w_colour"},
             {&edge, "edge.enabled", "fusion.w_edge"},
             {&temporal, "temporal.enabled", "fusion.w_temporal"},
             {&histogram, "histogram.enabled", "fusion.w_histogram"},
             {&li, "li.enabled", "fusion.w_li"}};
  }

  void updateFloorMasks(const AnalyticGroundModel& ground) {
    if (haveCamera && camera == ground.camera() && floorVisible.cols == ground.width() &&
        floorVisible.rows == ground.height())
      return;
    camera = ground.camera();
    haveCamera = true;
    floorVisible.create(ground.height(), ground.width());
    for (int v = 0; v < ground.height(); ++v) {
      uchar* f = floorVisible.ptr<uchar>(v);
      for (int u = 0; u < ground.width(); ++u) f[u] = ground.seesFloor(u, v) ? 255 : 0;
    }
    cv::bitwise_not(floorVisible, notFloor);
    raisedHeight = -1;
    minWidth = -1;
    // A new camera invalidates what was learned about the image.
    colour.reset();
    histogram.reset();
    havePrevious = false;
  }
};

ObstacleSegmenter::ObstacleSegmenter() : impl_(std::make_unique<Impl>()) {}
ObstacleSegmenter::~ObstacleSegmenter() = default;

std::vector<std::string> ObstacleSegmenter::detectorNames() const {
  std::vector<std::string> n;
  for (const auto& s : impl_->slots) n.push_back(s.det->name());
  return n;
}

void ObstacleSegmenter::reset() {
  for (auto& s : impl_->slots) s.det->reset();
  impl_->havePrevious = false;
}

void ObstacleSegmenter::setFloorModel(const ColourFloorModel& model) { impl_->colour.setModel(model); }

void ObstacleSegmenter::process(const Frame& frame, const AnalyticGroundModel& ground, const ParamValues& params,
                                SegmentationResult& out) {
  Impl& m = *impl_;
  if (frame.image.empty()) throw std::invalid_argument("segmenter: empty frame");
  if (frame.image.cols != ground.width() || frame.image.rows != ground.height())
    throw std::invalid_argument("segmenter: frame is " + std::to_string(frame.image.cols) + "x" +
                                std::to_string(frame.image.rows) + " but the camera model is " +
                                std::to_string(ground.width()) + "x" + std::to_string(ground.height()));
  if (frame.image.depth() != CV_8U) throw std::invalid_argument("segmenter: frame is not 8-bit");
  out.timings_ms.clear();

  auto t0 = Clock::now();
  // Bring the frame to BGR (cameras and files may give grey or BGRA).
  const Frame* cur = &frame;
  Frame converted;
  if (frame.image.channels() != 3) {
    const int code = frame.image.channels() == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_BGRA2BGR;
    cv::cvtColor(frame.image, m.bgr, code);
    converted = frame;
    converted.image = m.bgr;
    cur = &converted;
  }
  // Grey as in Li et al. eq. 1 (0.299 R + 0.587 G + 0.114 B), which is OpenCV's.
  cv::cvtColor(cur->image, m.gray, cv::COLOR_BGR2GRAY);
  m.updateFloorMasks(ground);
  out.timings_ms.emplace_back("grey", msSince(t0));

  DetectorInput in;
  in.frame = cur;
  in.gray = &m.gray;
  in.previous = m.havePrevious ? &m.previous : nullptr;
  in.previousGray = m.havePrevious ? &m.previousGray : nullptr;
  in.ground = &ground;
  in.floorVisible = &m.floorVisible;
  in.params = &params;

  // Detectors; `out.evidence` keeps its buffers between frames when reused.
  size_t n = 0;
  std::vector<double> weights;
  for (auto& s : m.slots) {
    if (!params.getBool(s.enableKey)) continue;
    t0 = Clock::now();
    if (out.evidence.size() <= n) out.evidence.emplace_back();
    out.evidence[n].first = s.det->name();
    s.det->detect(in, out.evidence[n].second);
    weights.push_back(params.get(s.weightKey));
    out.timings_ms.emplace_back(s.det->name(), msSince(t0));
    ++n;
  }
  out.evidence.resize(n);

  // Li et al.'s obstacle boxes and wall lines, with their floor points.
  out.boxes.clear();
  out.lines.clear();
  if (params.getBool("li.enabled")) {
    for (const auto& b : m.li.boxes()) {
      ObstacleBox ob;
      ob.box = b.box;
      ob.bottomMid = b.bottomMid;
      ob.onFloor = ground.seesFloor(b.bottomMid.x, b.bottomMid.y);
      if (ob.onFloor) ob.floor = ground.floorAtPixel(b.bottomMid.x, b.bottomMid.y);
      out.boxes.push_back(ob);
    }
    for (const auto& l : m.li.lines()) {
      WallLine wl;
      wl.a = {l[0], l[1]};
      wl.b = {l[2], l[3]};
      wl.onFloor = ground.seesFloor(l[0], l[1]) && ground.seesFloor(l[2], l[3]);
      if (wl.onFloor) {
        wl.floorA = ground.floorAtPixel(l[0], l[1]);
        wl.floorB = ground.floorAtPixel(l[2], l[3]);
      }
      out.lines.push_back(wl);
    }
  }

  t0 = Clock::now();
  const double threshold = params.get("fusion.threshold");
  const int minRun = params.getInt("contacts.min_run_px");
  const double maxRange = params.get("contacts.max_range_m");
  out.intensity.create(m.gray.size());
  if (params.getInt("fusion.mode") == 0) {
    // Eq. 8.1, I = sum_k w_k E_k, divided by the sum of the enabled weights when
    // normalising so that I stays in [0,1] whichever detectors are enabled.
    double wsum = 0;
    for (double w : weights) wsum += w;
    const double norm = (params.getBool("fusion.normalise") && wsum > 0) ? 1.0 / wsum : 1.0;
    if (n == 0) out.intensity.setTo(0);
    for (size_t k = 0; k < n; ++k) {
      if (k == 0) out.evidence[0].second.map.convertTo(out.intensity, CV_32F, weights[0] * norm);
      else cv::scaleAdd(out.evidence[k].second.map, weights[k] * norm, out.intensity, out.intensity);
    }
    if (norm == 1.0 && n > 1) cv::min(out.intensity, 1.0, out.intensity);
    cv::compare(out.intensity, threshold, out.obstacleMask, cv::CMP_GE);
  } else {
    // Column-wise median of the detectors' contact rows (Lorigo et al.): each
    // detector's evidence thresholded gives a contact row per column; the
    // median row over the detectors is the fused contact, obstacle above it.
    const int W = m.gray.cols, H = m.gray.rows;
    std::vector<std::vector<int>> rows(n);
    cv::Mat1b det;
    for (size_t k = 0; k < n; ++k) {
      cv::compare(out.evidence[k].second.map, threshold, det, cv::CMP_GE);
      cv::bitwise_or(det, m.notFloor, det);
      rows[k] = contactRowsPerColumn(det, ground, minRun);
    }
    out.obstacleMask.create(H, W);
    out.obstacleMask.setTo(0);
    out.intensity.setTo(0);
    std::vector<int> r(n);
    for (int u = 0; u < W; ++u) {
      if (n == 0) break;
      for (size_t k = 0; k < n; ++k) r[k] = rows[k][u];  // -1 = none up to the horizon
      std::sort(r.begin(), r.end());
      // Median of the rows; "none" (-1) sorts first and counts as the farthest;
      // of two middle rows the nearer (larger) one, to err on the safe side.
      const int med = (n % 2 == 1) ? r[n / 2] : std::max(r[n / 2 - 1], r[n / 2]);
      if (med >= 0) {
        out.obstacleMask(cv::Rect(u, 0, 1, med + 1)).setTo(255);
        out.intensity(cv::Rect(u, 0, 1, med + 1)).setTo(1.0f);
      }
    }
  }
  // Opening removes obstacle structures thinner than the kernel (tile grout,
  // specks) that would otherwise become contacts on a patterned floor.
  const int open = params.getInt("fusion.open_px");
  if (open > 1)
    cv::morphologyEx(out.obstacleMask, out.obstacleMask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, {open, open}));
  const double minHeight = params.get("fusion.min_height_m");
  if (minHeight > 0) {
    if (m.raisedHeight != minHeight) {
      m.raisedRow = raisedRowTable(ground, minHeight);
      m.raisedHeight = minHeight;
    }
    removeFlatRuns(out.obstacleMask, ground, m.raisedRow);
  }
  const double minWidth = params.get("fusion.min_width_m");
  if (minWidth > 0) {
    if (m.minWidth != minWidth) {
      m.minWidthPx = minWidthTable(ground, minWidth);
      m.minWidth = minWidth;
    }
    removeNarrowRuns(out.obstacleMask, m.minWidthPx);
  }
  cv::bitwise_or(out.obstacleMask, m.notFloor, out.obstacleMask);
  out.timings_ms.emplace_back("fusion", msSince(t0));

  t0 = Clock::now();
  out.contacts = extractContacts(out.obstacleMask, ground, maxRange, minRun);
  out.timings_ms.emplace_back("contacts", msSince(t0));

  // Keep this frame for the time derivative (swap: no copy, no allocation).
  std::swap(m.previousGray, m.gray);
  m.previous.t_s = cur->t_s;
  m.previous.seq = cur->seq;
  m.previous.odomPose = cur->odomPose;
  m.previous.image = cur->image;  // shares the caller's buffer; detectors read only
  m.havePrevious = true;
}

std::vector<float> minWidthTable(const AnalyticGroundModel& ground, double width_m) {
  const int W = ground.width(), H = ground.height();
  std::vector<float> t(H, 0.0f);
  const CameraModel& cam = ground.camera();
  const int u = W / 2;
  for (int v = 0; v < H; ++v) {
    if (!ground.seesFloor(u, v)) continue;
    const FloorPoint f = ground.floorAtPixel(u, v);
    // Offset the floor point sideways (perpendicular to its bearing) by the width.
    const double b = f.bearing_rad();
    const auto a = cam.projectRobot({f.x_m, f.y_m, 0.0});
    const auto c = cam.projectRobot({f.x_m - width_m * std::sin(b), f.y_m + width_m * std::cos(b), 0.0});
    if (a && c) t[v] = static_cast<float>(std::hypot(c->x() - a->x(), c->y() - a->y()));
  }
  return t;
}

int removeNarrowRuns(cv::Mat1b& mask, const std::vector<float>& minWidthPx) {
  if (static_cast<int>(minWidthPx.size()) != mask.rows) return 0;
  int cleared = 0;
  for (int v = 0; v < mask.rows; ++v) {
    const float need = minWidthPx[v];
    if (need <= 1.0f) continue;  // a one-pixel obstacle is still an obstacle
    uchar* row = mask.ptr<uchar>(v);
    int u = 0;
    while (u < mask.cols) {
      if (!row[u]) {
        ++u;
        continue;
      }
      const int start = u;
      while (u < mask.cols && row[u]) ++u;
      // Runs touching the image border may continue outside it: keep them.
      if (start > 0 && u < mask.cols && static_cast<float>(u - start) < need) {
        std::memset(row + start, 0, static_cast<size_t>(u - start));
        cleared += u - start;
      }
    }
  }
  return cleared;
}

std::vector<float> raisedRowTable(const AnalyticGroundModel& ground, double height_m) {
  const int W = ground.width(), H = ground.height();
  std::vector<float> t(static_cast<size_t>(W) * H, NAN);
  const CameraModel& cam = ground.camera();
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!ground.seesFloor(u, v)) continue;
      const FloorPoint f = ground.floorAtPixel(u, v);
      const auto px = cam.projectRobot({f.x_m, f.y_m, height_m});
      // Points above the camera's height never appear lower than the horizon: -inf means "any run is too short".
      t[static_cast<size_t>(v) * W + u] = px ? static_cast<float>(px->y()) : -INFINITY;
    }
  return t;
}

int removeFlatRuns(cv::Mat1b& mask, const AnalyticGroundModel& ground, const std::vector<float>& raisedRow) {
  const int W = mask.cols, H = mask.rows;
  if (W != ground.width() || H != ground.height() || raisedRow.size() != static_cast<size_t>(W) * H) return 0;
  const std::vector<int>& horizon = ground.horizonRow();
  thread_local cv::Mat1b t;
  cv::transpose(mask, t);
  int cleared = 0;
  for (int u = 0; u < W; ++u) {
    const int stop = horizon[u];
    if (stop >= H) continue;
    uchar* col = t.ptr<uchar>(u);
    int v = H - 1;
    while (v >= stop) {
      if (!col[v]) {
        --v;
        continue;
      }
      const int bottom = v;
      while (v >= stop && col[v]) --v;
      if (v < stop) break;  // the run reaches the horizon: it continues into what is not floor
      const int top = v + 1;
      const float need = raisedRow[static_cast<size_t>(bottom) * W + u];
      // The run must rise at least to where the raised point appears.
      if (std::isnan(need) || static_cast<float>(top) > need + 0.5f) {
        std::memset(col + top, 0, static_cast<size_t>(bottom - top + 1));
        cleared += bottom - top + 1;
      }
    }
  }
  if (cleared) cv::transpose(t, mask);
  return cleared;
}

std::vector<int> contactRowsPerColumn(const cv::Mat1b& mask, const AnalyticGroundModel& ground, int minRun_px) {
  const int W = mask.cols, H = mask.rows;
  const std::vector<int>& horizon = ground.horizonRow();
  minRun_px = std::max(1, minRun_px);
  std::vector<int> contact(W, -1);
  // Columns become contiguous rows of the transposed mask, so the bottom-up
  // scan of a free column skips eight zero bytes at a time.
  thread_local cv::Mat1b t;
  cv::transpose(mask, t);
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

std::vector<FloorContact> extractContacts(const cv::Mat1b& obstacleMask, const AnalyticGroundModel& ground,
                                          double maxRange_m) {
  return extractContacts(obstacleMask, ground, maxRange_m, 1);
}

std::vector<FloorContact> extractContacts(const cv::Mat1b& mask, const AnalyticGroundModel& ground,
                                          double maxRange_m, int minRun_px) {
  std::vector<FloorContact> contacts;
  if (mask.empty() || mask.cols != ground.width() || mask.rows != ground.height()) return contacts;
  const int W = mask.cols, H = mask.rows;
  const std::vector<int> rows = contactRowsPerColumn(mask, ground, minRun_px);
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
  return contacts;
}

const cv::Mat* shownEvidence(const SegmentationResult& r, const ParamValues& params) {
  const std::string v = params.getChoice("fusion.view");
  if (v == "fused" || v.empty()) return r.obstacleMask.empty() ? nullptr : &r.obstacleMask;
  for (const auto& [name, e] : r.evidence)
    if (name == v) return &e.map;
  return nullptr;
}

std::vector<ParamSpec> perceptionParams() {
  std::vector<ParamSpec> s;
  for (auto&& v : {ColourDetector::params(), EdgeDetector::params(), TemporalDetector::params(),
                   HistogramDetector::params(), LiDetector::params()})
    s.insert(s.end(), v.begin(), v.end());
  const std::string g = "Fusion (Clarke ch. 8)";
  s.push_back({"fusion.mode", "Fusion", "", ParamType::Choice, 0, 0, 1, 1,
               "Weighted sum of the evidence maps and a threshold (Clarke eq. 8.1), or the column-wise median "
               "of each detector's contact row (Lorigo et al.).",
               g, {"weighted_sum", "column_median"}});
  s.push_back({"fusion.w_colour", "Weight colour", "", ParamType::Double, 0.6, 0, 1, 0.05,
               "alpha in I = alpha C + beta E + gamma D (eq. 8.1).", g, {}});
  s.push_back({"fusion.w_edge", "Weight edge", "", ParamType::Double, 0.3, 0, 1, 0.05,
               "beta in I = alpha C + beta E + gamma D (eq. 8.1).", g, {}});
  s.push_back({"fusion.w_temporal", "Weight time derivative", "", ParamType::Double, 0.1, 0, 1, 0.05,
               "gamma in I = alpha C + beta E + gamma D (eq. 8.1).", g, {}});
  s.push_back({"fusion.w_histogram", "Weight histogram", "", ParamType::Double, 0.5, 0, 1, 0.05,
               "Weight of the reference-area histogram detector when enabled.", g, {}});
  s.push_back({"fusion.w_li", "Weight Li et al.", "", ParamType::Double, 0.5, 0, 1, 0.05,
               "Weight of the Li et al. box detector when enabled.", g, {}});
  s.push_back({"fusion.normalise", "Normalise weights", "", ParamType::Bool, 1, 0, 1, 1,
               "Divide I by the sum of the enabled detectors' weights, so I stays in [0,1].", g, {}});
  s.push_back({"fusion.threshold", "Obstacle threshold", "", ParamType::Double, 0.5, 0.01, 1.0, 0.01,
               "A pixel with fused intensity I at or above this is obstacle (also each detector's cut-off in "
               "column-median fusion).",
               g, {}});
  s.push_back({"fusion.open_px", "Remove thin structures", "px", ParamType::Int, 1, 1, 31, 1,
               "Morphological opening of the obstacle mask with a square of this side (1 = off); removes "
               "grout lines and specks thinner than it.",
               g, {}});
  s.push_back({"fusion.view", "Shown evidence", "", ParamType::Choice, 0, 0, 5, 1,
               "What the segmentation pane shows: the fused mask or one detector's evidence (see shownEvidence).",
               g, {"fused", "colour", "edge", "temporal", "histogram", "li"}});
  s.push_back({"fusion.min_height_m", "Minimum obstacle height", "m", ParamType::Double, 0.01, 0.0, 0.2, 0.001,
               "Obstacles stand up from the floor: a run of obstacle pixels up a column that is shorter than an "
               "object of this height standing at its base would be is flat (tile grout, tape, a shadow's edge) "
               "and is called floor. 0 = off.",
               g, {}});
  s.push_back({"fusion.min_width_m", "Minimum obstacle width", "m", ParamType::Double, 0.015, 0.0, 0.2, 0.001,
               "Obstacles have width: a run of obstacle pixels along an image row narrower than an object of this "
               "width at that row's floor distance (a grout line running toward the horizon) is called floor. "
               "0 = off.",
               g, {}});
  const std::string gc = "Floor contacts";
  s.push_back({"contacts.max_range_m", "Maximum range", "m", ParamType::Double, 3.0, 0.1, 20.0, 0.1,
               "Contacts farther than this are reported as free rays ending at this range.", gc, {}});
  s.push_back({"contacts.min_run_px", "Minimum obstacle run", "px", ParamType::Int, 3, 1, 50, 1,
               "A contact needs this many obstacle pixels in a row up the column (ignores specks).", gc, {}});
  return s;
}

}  // namespace sightline
