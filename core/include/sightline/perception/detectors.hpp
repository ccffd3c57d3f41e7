#pragma once
// The concrete single-frame (and two-frame) obstacle detectors. Each reads its
// parameters ("<name>.<param>") from DetectorInput::params on every frame, so a
// slider change applies to the next frame; each keeps its buffers between
// frames so that steady-state processing does not allocate.
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sightline/perception/detector.hpp"
#include "sightline/perception/segmenter.hpp"  // FillSpan

namespace sightline {

// Floor colour model of Clarke (seed 003, ch. 5): mean m and variance v per
// colour component, in Clarke's units (each component in [0,1]), either one
// value per component ("single") or one per pixel ("per-pixel", the 2-D model
// of ch. 5.1).
struct ColourFloorModel {
  // Chroma (issue 8, illumination-tolerant): chromaticity B/(B+G+R), G/(B+G+R)
  // and brightness (B+G+R)/3, compared with a brightness term that tolerates
  // a floor in shadow (see colour.shadow_ratio).
  enum class Space { RGB, HS, Chroma };
  Space space = Space::RGB;
  // Single model: one mean / variance per component (B,G,R or H,S; unused third = 0).
  cv::Vec3f mean{0, 0, 0}, variance{0, 0, 0};
  // Per-pixel model (empty if single): CV_32FC3 maps; `learned` 255 where the
  // pixel has its own statistics (elsewhere the single model is used).
  cv::Mat meanMap, varianceMap;
  cv::Mat1b learned;
  // Multi-modal single model (an extension of Clarke's, for two-tone floors
  // such as tiles and grout): k-means modes of the floor colour, each with its
  // own mean / variance and weight (share of the floor pixels); D is the
  // minimum of eq. 5.1 over the modes. Empty = the one mean / variance above.
  // `modesK` is the k they were learned with (modes below the minimum weight
  // are dropped, so modes.size() <= modesK).
  struct Mode {
    cv::Vec3f mean{0, 0, 0}, variance{0, 0, 0};
    float weight = 0;
  };
  std::vector<Mode> modes;
  int modesK = 1;
  bool valid = false;

  // Learn a per-pixel (and the single) model from images of floor only, e.g.
  // Clarke's floor data set; `region` (8U, 255 = use) limits which pixels are
  // floor in every image (empty = all). With k > 1 also the k colour modes
  // (k-means; modes below `minModeWeight` of the pixels are dropped). Pixels
  // outside the region get the single model in the per-pixel maps. Returns an
  // error message or "".
  std::string learnFromImages(const std::vector<cv::Mat>& bgrImages, const cv::Mat1b& region, Space s, int k = 1,
                              double minModeWeight = 0.05);
  // cv::FileStorage YAML/JSON; error message or "".
  std::string save(const std::string& path) const;
  std::string load(const std::string& path);
  // The same from the text of a model file; the messages name it `path`.
  // load() reads the file and calls this.
  std::string loadText(const std::string& text, const std::string& path);
};

// Converts a BGR 8UC3 image to the model's component space as CV_32FC3 in
// [0,1] (RGB: B,G,R; HS: H/180 (circular), S/255, 0; Chroma: B/sum, G/sum, sum/765).
void toModelSpace(const cv::Mat& bgr, ColourFloorModel::Space s, cv::Mat& out32f3);

// k colour modes of the model-space samples (CV_32FC3, one row or column of
// pixels) by k-means (deterministic seed), each with the mean / variance of its
// members and its weight; modes with weight below `minWeight` are dropped.
// Hue (HS) is clustered on the circle. Sorted by weight, largest first.
std::vector<ColourFloorModel::Mode> learnColourModes(const cv::Mat& samples32f3, ColourFloorModel::Space s, int k,
                                                     double minWeight);

// Clarke ch. 5, eq. 5.1: D = sum_i (p_i - m_i)^2 / (2 v_i^2 + 1), learned at run
// time from a safe region (bottom band or a trapezoid in front of the robot)
// with an adaptation rate; a safe region that the current model mostly calls
// obstacle (something fills it) does not update the model.
//
// Evidence from D (documented choice, not in the thesis): a linear ramp
// centred on the threshold t of half-width r*t — 0 for D <= t(1-r), 1 for
// D >= t(1+r), 0.5 at D = t — so that thresholding the evidence at 0.5
// reproduces Clarke's hard threshold, and r = 0 is exactly that threshold.
namespace detail {
class DrivenOverColours;
}

class ColourDetector final : public Detector {
 public:
  ColourDetector();
  ~ColourDetector() override;
  std::string name() const override { return "colour"; }
  void detect(const DetectorInput& in, Evidence& out) override;
  void reset() override;
  static std::vector<ParamSpec> params();

  const ColourFloorModel& model() const { return model_; }
  // A model learned offline (learnFromImages / load): used as the starting
  // model; with colour.adapt_rate = 0 it is never changed at run time.
  void setModel(const ColourFloorModel& m) { model_ = m; prior_ = m; }
  void setFloorModel(const ColourFloorModel& m) override { setModel(m); }
  // The safe region used for learning at run time for an image of this size.
  static cv::Mat1b safeRegion(const cv::Size& size, const ParamValues& p, const cv::Mat* floorVisible);

 private:
  struct RegionStats {
    cv::Vec3f mean{0, 0, 0}, var{0, 0, 0};
    int count = 0;
  };
  void prepareRegion(const DetectorInput& in);
  RegionStats safeRegionStats(const cv::Mat& src8, ColourFloorModel::Space s, bool perPixel, float maxD,
                              const ParamValues& p);
  void prepareRidgeFree(const DetectorInput& in);
  void learnIfNeeded(const cv::Mat& src8, ColourFloorModel::Space s, bool perPixel, int wantModes,
                     double minModeWeight, const RegionStats& rs);
  bool adapt(const cv::Mat& src8, ColourFloorModel::Space s, bool perPixel, int wantModes, double minModeWeight,
             const RegionStats& rs, double rate, float maxD, const ParamValues& p, Evidence& out);
  // The guard's hold (colour.guard_release_deg / _m): how far the robot has
  // turned and driven while the model was kept; true when it is released.
  bool releaseHeldModel(bool kept, const std::optional<Pose2D>& pose, const ParamValues& p, Evidence& out);
  void keepConnectedFloor(const DetectorInput& in, Evidence& out);
  // The safe-region check: true when a straight step edge near the band says
  // an object fills it and the surface beyond the edge is floor (it ends below
  // the horizon); `beyond` then holds that strip's statistics.
  bool checkRegion(const DetectorInput& in, const cv::Mat& src8, ColourFloorModel::Space s, float maxD,
                   RegionStats& beyond);
  void markBlockedBand(const DetectorInput& in, Evidence& out) const;
  // colour.driven_over_m: follows the colours driven over and lowers the evidence of those confirmed.
  void applyDrivenOver(const DetectorInput& in, const cv::Mat& src8, bool learn, float lo, float inv, float maxD,
                       Evidence& out);
  // Long straight step edges (wall bases, colour.wall_lines): what lies above them is obstacle.
  void markWallBases(const DetectorInput& in, Evidence& out);
  // Chroma space: capped (shadow-like) runs that reach up to the horizon are upright faces: obstacle.
  void promoteUprightShadows(const DetectorInput& in, float cap, Evidence& out) const;
  static int promoteSharpTopped(const cv::Mat1b& gray, int u, int from, float cap, cv::Mat1f& map);
  void halfTables(const GroundModel& g, double height_m, double width_m);
  // The connectivity check's half-resolution flat / narrow-run tables, horizon and floor-visible mask.
  std::vector<float> raisedHalf_, minWidthHalf_;
  std::vector<int> horizonHalf_;
  cv::Mat1b visibleHalf_, obstacleHalfT_;
  std::uint64_t tablesFor_ = 0;
  double tableHeight_ = -1, tableWidth_ = -1;
  ColourFloorModel model_, prior_;
  struct Hold {
    std::optional<Pose2D> last;  // the odometry of the previous held frame
    double turned_rad = 0, driven_m = 0;
  } hold_;
  // colour.confirm_m: a model is confirmed once the robot has driven over the
  // safe region it called floor; a kept model that calls the region obstacle
  // where the confirmed one calls it floor gave way to drift (it adapted to a
  // shadow or an obstacle's base) and the confirmed model comes back.
  struct Confirmed {
    struct Snapshot {
      double odometer_m = 0, theta_rad = 0;
      cv::Vec3f mean, var;
      float t = 0;  // the threshold it was judged with
    };
    std::deque<Snapshot> pending;
    std::optional<Snapshot> model;
    std::optional<Pose2D> last;
    double odometer_m = 0;  // forward travel (signed: backing off undoes it)
  } confirmed_;
  // Each frame: the forward odometer, snapshots of a model that explains its
  // region (`candidate`: not kept, not blocked; regionObstacle small), confirmation.
  void followConfirmed(const std::optional<Pose2D>& pose, bool candidate, double regionObstacle, float t,
                       const ParamValues& p, Evidence& out);
  // A kept model: the confirmed one instead when it calls the region floor.
  bool restoreConfirmed(const cv::Mat& src8, double regionObstacle, const ParamValues& p, Evidence& out);
  double regionObstacle_ = 0;  // the fraction adapt() found
  std::unique_ptr<detail::DrivenOverColours> driven_;
  cv::Mat space_, region_, work_, samples_, labels_;
  std::vector<float> thresholdScratch_;  // regionThreshold's D values
  std::vector<int> checkSums_;
  cv::Mat1b ridgeHalf_, ridgeTmp_;  // the grey image at half resolution without thin lines (both checks)
  int ridgeTop_ = 0;
  cv::Mat1b strip_;
  double lineA_ = 0, lineB_ = 0;  // the blocking edge: row a + b u
  cv::Mat1b inliers_, floorHalf_, regionHalf_, reachedHalf_;
  std::vector<FillSpan> fillStack_;
  cv::Size regionSize_;
  std::vector<double> regionKey_;
  cv::Rect regionBox_, regionHalfBox_;
};

// Clarke ch. 6: N passes of a 3x3 Gaussian blur, Canny, then per column the
// lowest edge pixel and everything above it is obstacle (evidence 1).
class EdgeDetector final : public Detector {
 public:
  std::string name() const override { return "edge"; }
  void detect(const DetectorInput& in, Evidence& out) override;
  static std::vector<ParamSpec> params();
  const cv::Mat1b& edges() const { return edges_; }  // the last frame's Canny output, at the analysis level

 private:
  cv::Mat pyramid_[2], blurA_, blurB_;
  cv::Mat1b edges_;
  std::vector<int> lowest_, fillRow_;
};

// Clarke ch. 7: |grey_t - grey_{t-1}| > threshold -> evidence 1; 0 for the first frame.
class TemporalDetector final : public Detector {
 public:
  std::string name() const override { return "temporal"; }
  void detect(const DetectorInput& in, Evidence& out) override;
  static std::vector<ParamSpec> params();

 private:
  cv::Mat1b diff_;
};

// Reference-area colour histograms (Ulrich & Nourbakhsh 2000; Lorigo et al.
// 1997, as cited by the seeds): hue and value histograms of the safe region
// (the colour detector's region parameters); a pixel whose hue bin (when it is
// saturated enough for hue to mean something) or value bin holds less than a
// threshold fraction of the reference pixels is obstacle.
class HistogramDetector final : public Detector {
 public:
  std::string name() const override { return "histogram"; }
  void detect(const DetectorInput& in, Evidence& out) override;
  void reset() override { valid_ = false; }
  static std::vector<ParamSpec> params();

 private:
  std::vector<double> hue_, val_;  // normalised histograms
  bool valid_ = false;
  cv::Mat hsv_;
};

// Li et al. (seed 001 §II, §V): grey (eq. 1), binarisation (eq. 2, t = 128),
// median filter, Canny, morphological closing, connected-component labelling;
// each component's bounding box inside the visual domain (the lower 3/5 of the
// image) is an obstacle (evidence 1 inside the box). Hough lines on the edges
// are reported as line overlays (Evidence::lines), the boxes as box overlays.
class LiDetector final : public Detector {
 public:
  struct Box {
    cv::Rect box;
    cv::Point bottomMid;
  };
  std::string name() const override { return "li"; }
  void detect(const DetectorInput& in, Evidence& out) override;
  static std::vector<ParamSpec> params();
  const std::vector<Box>& boxes() const { return boxes_; }
  const std::vector<cv::Vec4i>& lines() const { return lines_; }
  const cv::Mat1b& edges() const { return edges_; }

 private:
  cv::Mat1b bin_, med_, edges_, closed_;
  cv::Mat labels_, stats_, centroids_;
  std::vector<Box> boxes_;
  std::vector<cv::Vec4i> lines_;
};

}  // namespace sightline
