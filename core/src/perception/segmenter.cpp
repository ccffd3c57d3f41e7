// Runs the registered detectors that are enabled, fuses them (Clarke, seed
// 003, ch. 8, eq. 8.1), cleans the mask and extracts the per-column floor
// contacts.
#include "sightline/perception/segmenter.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "sightline/perception/detector_registry.hpp"
#include "sightline/perception/detectors.hpp"
#include "sightline/perception/mask_kernels.hpp"
#include "sightline/perception/two_frame/floor_verifier.hpp"
#include "bgr_grey.hpp"
#include "flat_runs.hpp"
#include "fuse_kernels.hpp"

namespace sightline {
namespace {
// Parameters read here (checked against the table by a test).
const DoubleParam kContactsMaxRangeM{"contacts.max_range_m"};
const IntParam kContactsMinRunPx{"contacts.min_run_px"};
const DoubleParam kFusionMinHeightM{"fusion.min_height_m"};
const DoubleParam kFusionMinWidthM{"fusion.min_width_m"};
const ChoiceParam kFusionMode{"fusion.mode"};
const BoolParam kFusionNormalise{"fusion.normalise"};
const IntParam kFusionOpenPx{"fusion.open_px"};
const DoubleParam kFusionThreshold{"fusion.threshold"};
const BoolParam kGeometryVerify{"geometry.verify"};


using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Floor points of a detector's overlays, through the ground model.
void attachFloorPoints(Evidence& e, const GroundModel& g) {
  const auto inside = [&](cv::Point p) { return p.x >= 0 && p.y >= 0 && p.x < g.width() && p.y < g.height(); };
  const auto sees = [&](cv::Point p) { return inside(p) && g.seesFloor(p.x, p.y); };
  for (ObstacleBox& b : e.boxes) {
    b.onFloor = sees(b.bottomMid);
    if (b.onFloor) b.floor = g.floorAtPixel(b.bottomMid.x, b.bottomMid.y);
  }
  for (WallLine& l : e.lines) {
    l.onFloor = sees(l.a) && sees(l.b);
    if (!l.onFloor) continue;
    l.floorA = g.floorAtPixel(l.a.x, l.a.y);
    l.floorB = g.floorAtPixel(l.b.x, l.b.y);
  }
}

}  // namespace

struct ObstacleSegmenter::Impl {
  struct Slot {
    const DetectorInfo* info;  // valid while the registry generation is unchanged
    std::string name, enableKey, weightKey;
    std::unique_ptr<Detector> det;
  };
  std::vector<Slot> slots;
  std::uint64_t generation = 0;
  std::shared_ptr<const ColourFloorModel> floorModel;  // given to detectors that take one

  cv::Mat1b gray, previousGray;
  Frame previous;
  bool havePrevious = false;
  cv::Mat bgr;  // converted input when the frame is not BGR
  // Per ground model: where pixels do not see the floor.
  std::uint64_t groundId = 0;
  cv::Mat1b notFloor, notFloorT, columnDet;
  cv::Mat1b maskT;  // the cleaned mask transposed: shared by the run filters and the contact scan
  // Per ground model and height / width: the flat- and narrow-run tables.
  std::vector<float> raisedRow, minWidthPx, minDepthPx;
  std::vector<std::int16_t> raisedKeep;  // raisedRow as the flat-run filter's 16-bit table
  double raisedHeight = -1, minWidth = -1;
  std::vector<double> weights;
  two_frame::FloorVerifier verifier;  // geometric verification of the fused mask

  // (Re)builds the detectors when the registry changed; a detector that stays
  // keeps its state.
  void syncDetectors() {
    if (generation == detectorRegistryGeneration()) return;
    generation = detectorRegistryGeneration();
    std::vector<Slot> next;
    for (const DetectorInfo& info : detectorRegistry()) {
      auto old = std::find_if(slots.begin(), slots.end(), [&](const Slot& s) { return s.name == info.name && s.det; });
      Slot s{&info, info.name, info.enableKey(), info.weightKey(), nullptr};
      if (old != slots.end()) {
        s.det = std::move(old->det);
      } else {
        s.det = info.make();
        if (floorModel && info.needs.colourModel) s.det->setFloorModel(*floorModel);
      }
      next.push_back(std::move(s));
    }
    slots = std::move(next);
  }

  void updateFloorMasks(const GroundModel& ground) {
    if (groundId == ground.id()) return;
    const bool first = groundId == 0;
    groundId = ground.id();
    cv::bitwise_not(ground.floorVisible(), notFloor);
    transposeMask(notFloor, notFloorT);
    raisedHeight = -1;
    minWidth = -1;
    if (first) return;
    // A new camera or ground model invalidates what was learned about the image.
    for (auto& s : slots) s.det->reset();
    verifier.reset();
    havePrevious = false;
  }

  const Frame* prepare(const Frame& frame, const GroundModel& ground, Frame& converted);
  size_t runDetectors(const DetectorInput& in, const ParamValues& params, SegmentationResult& out);
  void fuseWeighted(SegmentationResult& out, size_t n, const ParamValues& params);
  void fuseColumnMedian(SegmentationResult& out, size_t n, const GroundModel& ground, const ParamValues& params);
  void cleanMask(cv::Mat1b& mask, const GroundModel& ground, const ParamValues& params);
  void verify(const DetectorInput& in, SegmentationResult& out);
  void keepAsPrevious(const Frame& cur);
};

ObstacleSegmenter::ObstacleSegmenter() : impl_(std::make_unique<Impl>()) { impl_->syncDetectors(); }
ObstacleSegmenter::~ObstacleSegmenter() = default;

std::vector<std::string> ObstacleSegmenter::detectorNames() const {
  impl_->syncDetectors();
  std::vector<std::string> n;
  for (const auto& s : impl_->slots) n.push_back(s.name);
  return n;
}

void ObstacleSegmenter::reset() {
  for (auto& s : impl_->slots) s.det->reset();
  impl_->verifier.reset();
  impl_->havePrevious = false;
}

void ObstacleSegmenter::setFloorModel(const ColourFloorModel& model) {
  impl_->floorModel = std::make_shared<const ColourFloorModel>(model);
  impl_->syncDetectors();
  for (auto& s : impl_->slots)
    if (s.info->needs.colourModel) s.det->setFloorModel(model);
}

const Frame* ObstacleSegmenter::Impl::prepare(const Frame& frame, const GroundModel& ground, Frame& converted) {
  if (frame.image.empty()) throw std::invalid_argument("segmenter: empty frame");
  if (frame.image.cols != ground.width() || frame.image.rows != ground.height())
    throw std::invalid_argument("segmenter: frame is " + std::to_string(frame.image.cols) + "x" +
                                std::to_string(frame.image.rows) + " but the camera model is " +
                                std::to_string(ground.width()) + "x" + std::to_string(ground.height()));
  if (frame.image.depth() != CV_8U) throw std::invalid_argument("segmenter: frame is not 8-bit");
  syncDetectors();
  // Bring the frame to BGR (cameras and files may give grey or BGRA).
  const Frame* cur = &frame;
  if (frame.image.channels() != 3) {
    const int code = frame.image.channels() == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_BGRA2BGR;
    cv::cvtColor(frame.image, bgr, code);
    converted = frame;
    converted.image = bgr;
    cur = &converted;
  }
  // Grey as in Li et al. eq. 1 (0.299 R + 0.587 G + 0.114 B), OpenCV's to the bit (bgr_grey.hpp).
  bgrToGrey(cur->image, gray);
  updateFloorMasks(ground);
  return cur;
}

// Runs each enabled detector into `out.evidence` (buffers kept between frames
// when `out` is reused) with its weight in `weights`; returns how many ran.
size_t ObstacleSegmenter::Impl::runDetectors(const DetectorInput& in, const ParamValues& params,
                                              SegmentationResult& out) {
  size_t n = 0;
  weights.clear();
  out.boxes.clear();
  out.lines.clear();
  for (auto& s : slots) {
    if (!params.getBool(s.enableKey)) continue;
    const auto t0 = Clock::now();
    if (out.evidence.size() <= n) out.evidence.emplace_back();
    auto& [name, ev] = out.evidence[n];
    name = s.name;
    ev.boxes.clear();
    ev.lines.clear();
    s.det->detect(in, ev);
    attachFloorPoints(ev, *in.ground);
    out.boxes.insert(out.boxes.end(), ev.boxes.begin(), ev.boxes.end());
    out.lines.insert(out.lines.end(), ev.lines.begin(), ev.lines.end());
    weights.push_back(params.get(s.weightKey));
    out.timings_ms.emplace_back(s.name, msSince(t0));
    ++n;
  }
  out.evidence.resize(n);
  return n;
}

// Eq. 8.1, I = sum_k w_k E_k, divided by the sum of the enabled weights when
// normalising so that I stays in [0,1] whichever detectors are enabled.
void ObstacleSegmenter::Impl::fuseWeighted(SegmentationResult& out, size_t n, const ParamValues& params) {
  double wsum = 0;
  for (double w : weights) wsum += w;
  const double norm = (params.get(kFusionNormalise) && wsum > 0) ? 1.0 / wsum : 1.0;
  const float threshold = static_cast<float>(params.get(kFusionThreshold));
  if (n == 0) {
    out.intensity.setTo(0);
    cv::compare(out.intensity, threshold, out.obstacleMask, cv::CMP_GE);
    return;
  }
  // One pass: the weighted sum (clamped to 1 when not normalised) and the
  // threshold, sixteen pixels at a time (fuse_kernels.hpp), then the row's rest.
  const cv::Size size = out.evidence[0].second.map.size();
  out.intensity.create(size);
  out.obstacleMask.create(size);
  const bool clampToOne = norm == 1.0 && n > 1;
  std::vector<float> w(n);
  std::vector<const float*> src(n);
  for (size_t k = 0; k < n; ++k) w[k] = static_cast<float>(weights[k] * norm);
  const float clampTo = clampToOne ? 1.0f : std::numeric_limits<float>::infinity();
  for (int v = 0; v < size.height; ++v) {
    for (size_t k = 0; k < n; ++k) src[k] = out.evidence[k].second.map.ptr<float>(v);
    float* dst = out.intensity.ptr<float>(v);
    uchar* mask = out.obstacleMask.ptr<uchar>(v);
    int u = fuseWeightedRow16(src.data(), w.data(), n, clampTo, threshold, size.width, dst, mask);
    for (; u < size.width; ++u) {
      float acc = src[0][u] * w[0];
      for (size_t k = 1; k < n; ++k) acc += src[k][u] * w[k];
      if (clampToOne) acc = std::min(acc, 1.0f);
      dst[u] = acc;
      mask[u] = acc >= threshold ? 255 : 0;
    }
  }
}

// Column-wise median of the detectors' contact rows (Lorigo et al.): each
// detector's evidence thresholded gives a contact row per column; the median
// row over the detectors is the fused contact, obstacle above it.
void ObstacleSegmenter::Impl::fuseColumnMedian(SegmentationResult& out, size_t n, const GroundModel& ground,
                                               const ParamValues& params) {
  const int W = gray.cols, H = gray.rows;
  const double threshold = params.get(kFusionThreshold);
  const int minRun = params.get(kContactsMinRunPx);
  std::vector<std::vector<int>> rows(n);
  for (size_t k = 0; k < n; ++k) {
    cv::compare(out.evidence[k].second.map, threshold, columnDet, cv::CMP_GE);
    cv::bitwise_or(columnDet, notFloor, columnDet);
    rows[k] = contactRowsPerColumn(columnDet, ground, minRun);
  }
  out.obstacleMask.create(H, W);
  out.obstacleMask.setTo(0);
  out.intensity.setTo(0);
  std::vector<int> r(n);
  for (int u = 0; u < W && n > 0; ++u) {
    for (size_t k = 0; k < n; ++k) r[k] = rows[k][u];  // -1 = none up to the horizon
    std::sort(r.begin(), r.end());
    // Median of the rows; "none" (-1) sorts first and counts as the farthest;
    // of two middle rows the nearer (larger) one, to err on the safe side.
    const int med = (n % 2 == 1) ? r[n / 2] : std::max(r[n / 2 - 1], r[n / 2]);
    if (med < 0) continue;
    out.obstacleMask(cv::Rect(u, 0, 1, med + 1)).setTo(255);
    out.intensity(cv::Rect(u, 0, 1, med + 1)).setTo(1.0f);
  }
}

// Opening, the flat- and narrow-run filters, and "above the horizon is obstacle".
void ObstacleSegmenter::Impl::cleanMask(cv::Mat1b& mask, const GroundModel& ground, const ParamValues& params) {
  // Opening removes obstacle structures thinner than the kernel (tile grout,
  // specks) that would otherwise become contacts on a patterned floor.
  const int open = params.get(kFusionOpenPx);
  if (open > 1)
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {open, open}));
  // One transpose: the flat-run filter works on it (clearing the mask in step),
  // the narrow-run filter keeps it in step, the contact scan reads it.
  transposeMask(mask, maskT);
  const double minHeight = params.get(kFusionMinHeightM);
  if (minHeight > 0 && mask.cols == ground.width() && mask.rows == ground.height()) {
    // The filter's table in 16 bits where that is exact (flat_runs.hpp).
    const bool compact = mask.rows < 32767;
    if (raisedHeight != minHeight) {
      raisedRow = raisedRowTable(ground, minHeight);
      raisedKeep.clear();
      if (compact) {
        raisedKeep = flatRunKeepTable(raisedRow);
        raisedRow.clear();
      }
      raisedHeight = minHeight;
    }
    if (compact) removeFlatRunsMirrored(maskT, ground.horizonRow(), raisedKeep, &mask);
    else removeFlatRunsMirrored(maskT, ground.horizonRow(), raisedRow, &mask);
  }
  const double width = params.get(kFusionMinWidthM);
  if (width > 0) {
    if (minWidth != width) {
      minWidthPx = minWidthTable(ground, width);
      minDepthPx = minDepthTable(ground, width);
      minWidth = width;
    }
    removeNarrowRuns(mask, minWidthPx, &maskT, &minDepthPx);
  }
  cv::bitwise_or(mask, notFloor, mask);
  cv::bitwise_or(maskT, notFloorT, maskT);
}

// Geometric verification of the fused mask over two frames (floor_verifier.hpp):
// a no-op without odometry or a usable pair.
void ObstacleSegmenter::Impl::verify(const DetectorInput& in, SegmentationResult& out) {
  const auto t0 = Clock::now();
  const two_frame::VerifyStats st = verifier.apply(in, out.obstacleMask);
  out.geometry["ran"] = st.ran ? 1 : 0;
  out.geometry["pair_status"] = static_cast<double>(st.status);
  out.geometry["refined"] = st.pair.refined ? 1 : 0;
  out.geometry["consistent_px"] = st.consistentPx;
  out.geometry["violating_px"] = st.violatingPx;
  out.geometry["raised_points"] = st.raisedPoints;
  out.geometry["promoted_px"] = st.promotedPx;
  out.geometry["demoted_px"] = st.demotedPx;
  out.timings_ms.emplace_back("geometry", msSince(t0));
}

// Keep this frame for the time derivative (swap: no copy, no allocation).
void ObstacleSegmenter::Impl::keepAsPrevious(const Frame& cur) {
  std::swap(previousGray, gray);
  previous.t_s = cur.t_s;
  previous.seq = cur.seq;
  previous.odomPose = cur.odomPose;
  previous.image = cur.image;  // shares the caller's buffer; detectors read only
  havePrevious = true;
}

void ObstacleSegmenter::process(const Frame& frame, const GroundModel& ground, const ParamValues& params,
                                SegmentationResult& out) {
  Impl& m = *impl_;
  out.timings_ms.clear();
  auto t0 = Clock::now();
  Frame converted;
  const Frame* cur = m.prepare(frame, ground, converted);
  out.timings_ms.emplace_back("grey", msSince(t0));

  DetectorInput in;
  in.frame = cur;
  in.gray = &m.gray;
  in.previous = m.havePrevious ? &m.previous : nullptr;
  in.previousGray = m.havePrevious ? &m.previousGray : nullptr;
  in.ground = &ground;
  in.camera = &ground.camera();
  in.floorVisible = &ground.floorVisible();
  in.odomPose = cur->odomPose;
  if (m.havePrevious) in.previousOdomPose = m.previous.odomPose;
  in.params = &params;
  const size_t n = m.runDetectors(in, params, out);

  t0 = Clock::now();
  out.intensity.create(m.gray.size());
  if (params.index(kFusionMode) == 0) m.fuseWeighted(out, n, params);
  else m.fuseColumnMedian(out, n, ground, params);
  double fusion_ms = msSince(t0);
  out.geometry.clear();
  if (params.get(kGeometryVerify)) m.verify(in, out);  // its own "geometry" timing
  t0 = Clock::now();
  m.cleanMask(out.obstacleMask, ground, params);
  fusion_ms += msSince(t0);
  out.timings_ms.emplace_back("fusion", fusion_ms);

  t0 = Clock::now();
  extractContacts(out.obstacleMask, ground, params.get(kContactsMaxRangeM), params.get(kContactsMinRunPx),
                  out.contacts, &m.maskT);
  out.timings_ms.emplace_back("contacts", msSince(t0));
  m.keepAsPrevious(*cur);
}

const cv::Mat* shownEvidence(const SegmentationResult& r, const std::string& view) {
  if (view == "fused" || view.empty()) return r.obstacleMask.empty() ? nullptr : &r.obstacleMask;
  for (const auto& [name, e] : r.evidence)
    if (name == view) return &e.map;
  return nullptr;
}

}  // namespace sightline
