#include "sightline/perception/two_frame/two_frame_pair.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace sightline::two_frame {

RefineParams RefineParams::read(const ParamValues& p, const std::string& prefix) {
  RefineParams r;
  r.mode = static_cast<Refinement>(p.getInt(prefix + ".refine"));
  r.maxCorrection_px = p.get(prefix + ".refine_max_correction_px");
  r.maxRange_m = p.get(prefix + ".refine_max_range_m");
  return r;
}

std::vector<ParamSpec> refineParamSpecs(const std::string& prefix, const std::string& group, Refinement def) {
  return {
      {prefix + ".refine", "Refine homography", "", ParamType::Choice, static_cast<double>(def), 0, 1, 1,
       "Refine the odometry homography by aligning the floor region of the two frames over the planar motion "
       "(x, y, heading; Gauss-Newton on the grey levels) so that odometry noise does not create false obstacles.",
       group, {"off", "planar"}},
      {prefix + ".refine_max_correction_px", "Largest refinement", "px", ParamType::Double, 6, 0, 100, 0.5,
       "A refined homography that moves floor points by more than this from the odometry one is rejected "
       "(the alignment locked onto something other than the floor).",
       group, {}},
      {prefix + ".refine_max_range_m", "Alignment range", "m", ParamType::Double, 2.0, 0.2, 10, 0.1,
       "Only the floor within this range of the robot is aligned.", group, {}},
  };
}

void PairResult::addDiagnostics(std::map<std::string, double>& d) const {
  d["pair_status"] = static_cast<double>(status);
  if (status != PairStatus::Ok) {
    d[std::string("neutral_") + pairStatusName(status)] = 1;
    return;
  }
  d["pair_baseline_mm"] = baseline_m * 1e3;
  d["pair_dtheta_deg"] = dtheta_rad * 180.0 / M_PI;
  d["pair_age_frames"] = refIndex + 1;
  d["refined"] = refined ? 1 : 0;
  d["refine_correction_px"] = refineCorrection_px;
}

void TwoFramePair::reset() {
  buffer_.clear();
  havePose_ = false;
  anyFrame_ = false;
}

void TwoFramePair::updateFloorMask(const CameraModel& cam, double maxRange_m, bool cameraChanged) {
  const cv::Size ws = maps_.workingSize();
  if (!cameraChanged && floorMask_.size() == ws && maskRange_ == maxRange_m) return;
  maskRange_ = maxRange_m;
  alMaskRange_ = -1;  // the alignment region follows
  floorMask_.create(ws);
  const Eigen::Matrix3d r = cam.robotFromCamera();
  const Eigen::Vector3d c = cam.positionInRobot();
  const double s = maps_.scale();
  for (int v = 0; v < ws.height; ++v)
    for (int u = 0; u < ws.width; ++u) {
      const double uf = (u + 0.5) / s - 0.5, vf = (v + 0.5) / s - 0.5;
      const Eigen::Vector3d ray = r * Eigen::Vector3d((uf - cam.cx) / cam.fx, (vf - cam.cy) / cam.fy, 1.0);
      bool floor = false;
      if (ray.z() < -1e-6) {
        const double t = -c.z() / ray.z();
        floor = std::hypot(c.x() + t * ray.x(), c.y() + t * ray.y()) <= maxRange_m;
      }
      floorMask_(v, u) = floor ? 255 : 0;
    }
}

PairResult TwoFramePair::prepare(const DetectorInput& in, const PairParams& pp, const RefineParams& rp,
                                 double scale, bool colour) {
  PairResult r;
  havePose_ = false;
  if (!in.frame || in.frame->image.empty() || !in.ground ||
      in.frame->image.cols != in.ground->camera().width || in.frame->image.rows != in.ground->camera().height) {
    r.status = PairStatus::NoCamera;
    return r;
  }
  const CameraModel& cam = in.ground->camera();
  // Frames taken with another mount, lens or working scale do not pair with this one.
  const bool cameraChanged = maps_.update(cam, scale);
  if (cameraChanged) buffer_.clear();
  updateFloorMask(cam, rp.maxRange_m, cameraChanged);
  const cv::Mat& img = in.frame->image;
  if (colour && img.channels() == 3) {
    maps_.toWorking(img, curImage_);
    cv::cvtColor(curImage_, curGray_, cv::COLOR_BGR2GRAY);
  } else {
    curImage_.release();
    if (in.gray && in.gray->size() == img.size() && in.gray->type() == CV_8UC1) {
      maps_.toWorking(*in.gray, curGray_);  // the segmenter's grey: no second conversion
    } else if (img.channels() == 3) {
      cv::cvtColor(img, fullGray_, cv::COLOR_BGR2GRAY);
      maps_.toWorking(fullGray_, curGray_);
    } else {
      maps_.toWorking(img, curGray_);
    }
  }

  const Frame& f = *in.frame;
  if (anyFrame_ && f.seq < lastSeq_) buffer_.clear();  // a new source: old frames do not pair
  anyFrame_ = true;
  lastSeq_ = f.seq;
  if (!f.odomPose) {
    r.status = PairStatus::NoOdometry;
    return r;
  }
  havePose_ = true;
  curPose_ = *f.odomPose;
  curT_ = f.t_s;
  curSeq_ = f.seq;
  if (buffer_.capacity() != pp.bufferFrames) buffer_.setCapacity(pp.bufferFrames);

  const PairSelection sel = buffer_.select(curPose_, curT_, pp);
  r.status = sel.status;
  if (sel.status != PairStatus::Ok) return r;
  r.refIndex = sel.index;
  r.baseline_m = sel.baseline_m;
  r.dtheta_rad = sel.dtheta_rad;
  const BufferedFrame& ref = buffer_.at(sel.index);
  const cv::Matx33d s = scaleMatrix(maps_.scale());
  r.odometryH = s * groundHomography(cam, ref.pose, curPose_) * s.inv();
  r.H = r.odometryH;
  r.refPose = ref.pose;
  r.curPose = curPose_;
  r.epipole = s * epipoleInCurrent(cam, ref.pose, curPose_);
  if (rp.mode == Refinement::Planar) {
    cv::Matx33d h;
    double corr = 0;
    Pose2D refined = ref.pose;
    if (refine(cam, r, ref, rp, h, corr, refined)) {
      r.H = h;
      r.refPose = refined;
      r.refined = true;
    }
    r.refineCorrection_px = corr;
  }
  return r;
}

namespace {

// Huber threshold of the photometric residual (grey levels of the blurred
// alignment images): larger residuals (an obstacle inside the floor region, a
// moving shadow) weigh less, as in robust direct alignment.
constexpr double kHuber = 8.0;

struct NormalEquations {
  cv::Matx33d a = cv::Matx33d::zeros();
  cv::Vec3d b{0, 0, 0};
  double cost = 0;  // mean robust cost over all points (one outside the reference costs an outlier's)
};

// Bilinear sample of the packed (grey, d/du, d/dv) image at (x, y), pixel
// centres at integers; false outside.
inline bool sample3(const cv::Mat3f& img, double x, double y, cv::Vec3f& out) {
  if (!(x >= 0 && y >= 0 && x < img.cols - 1 && y < img.rows - 1)) return false;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const cv::Vec3f* r0 = img.ptr<cv::Vec3f>(y0) + x0;
  const cv::Vec3f* r1 = img.ptr<cv::Vec3f>(y0 + 1) + x0;
  out = (r0[0] * (1 - fx) + r0[1] * fx) * (1 - fy) + (r1[0] * (1 - fx) + r1[1] * fx) * fy;
  return true;
}

// Robust Gauss-Newton normal equations of the residual ref(hinv p) - cur(p)
// over the points, with the analytic Jacobian: the reference's gradient at
// the warped point times the derivative of the warped point along each pose
// parameter (dh[k] = d hinv / d pose_k).
NormalEquations normalEquations(const std::vector<cv::Vec3f>& pts, const cv::Mat3f& ref, const cv::Matx33d& hinv,
                                const cv::Matx33d (&dh)[3]) {
  NormalEquations e;
  double a[6] = {0, 0, 0, 0, 0, 0}, b[3] = {0, 0, 0}, cost = 0;
  // Rows of hinv and of the three derivatives, for one multiply-add each per point.
  double m[4][9];
  for (int i = 0; i < 9; ++i) {
    m[0][i] = hinv.val[i];
    for (int k = 0; k < 3; ++k) m[k + 1][i] = dh[k].val[i];
  }
  for (const cv::Vec3f& p : pts) {
    const double u = p[0], v = p[1];
    const double x0 = m[0][0] * u + m[0][1] * v + m[0][2], x1 = m[0][3] * u + m[0][4] * v + m[0][5],
                 x2 = m[0][6] * u + m[0][7] * v + m[0][8];
    cv::Vec3f s;
    if (!(x2 > 1e-9) || !sample3(ref, x0 / x2, x1 / x2, s)) {
      cost += 0.5 * kHuber * kHuber;
      continue;
    }
    const double iz = 1.0 / x2, qx = x0 * iz, qy = x1 * iz;
    const double r = s[0] - p[2];
    double j[3];
    for (int k = 0; k < 3; ++k) {
      const double* d = m[k + 1];
      const double d0 = d[0] * u + d[1] * v + d[2], d1 = d[3] * u + d[4] * v + d[5], d2 = d[6] * u + d[7] * v + d[8];
      j[k] = (s[1] * (d0 - qx * d2) + s[2] * (d1 - qy * d2)) * iz;
    }
    const double ar = std::abs(r);
    const double w = ar <= kHuber ? 1.0 : kHuber / ar;
    cost += ar <= kHuber ? 0.5 * r * r : kHuber * (ar - 0.5 * kHuber);
    const double wj0 = w * j[0], wj1 = w * j[1], wj2 = w * j[2];
    b[0] += wj0 * r;
    b[1] += wj1 * r;
    b[2] += wj2 * r;
    a[0] += wj0 * j[0];
    a[1] += wj0 * j[1];
    a[2] += wj0 * j[2];
    a[3] += wj1 * j[1];
    a[4] += wj1 * j[2];
    a[5] += wj2 * j[2];
  }
  e.a = cv::Matx33d(a[0], a[1], a[2], a[1], a[3], a[4], a[2], a[4], a[5]);
  e.b = cv::Vec3d(b[0], b[1], b[2]);
  e.cost = cost / std::max<size_t>(1, pts.size());
  return e;
}

}  // namespace

void TwoFramePair::alignmentImage(const cv::Mat& gray, cv::Size es, cv::Mat1f& out) {
  cv::resize(gray, alTmp_, es, 0, 0, cv::INTER_AREA);
  alTmp_.convertTo(out, CV_32F);
  cv::GaussianBlur(out, out, cv::Size(5, 5), 1.2);
}

void TwoFramePair::selectAlignmentPoints(cv::Size es) {
  // The alignment region at the alignment size (rebuilt only when it changes).
  if (alMask_.size() != es || alMaskRange_ != maskRange_) {
    cv::resize(floorMask_, alMask_, es, 0, 0, cv::INTER_NEAREST);
    alMaskRange_ = maskRange_;
  }
  // The strongest grey-level gradient of the current image in each 3x3 block
  // of the region: the pixels that carry alignment information, one per
  // block so that no single edge dominates.
  cv::Sobel(alCur_, alGx_, CV_32F, 1, 0, 1, 0.5);
  cv::Sobel(alCur_, alGy_, CV_32F, 0, 1, 1, 0.5);
  alPoints_.clear();
  constexpr int kBlock = 3;
  constexpr float kMinGradient2 = 0.25f;  // (0.5 grey level per pixel)^2
  for (int by = 1; by + kBlock <= es.height - 1; by += kBlock)
    for (int bx = 1; bx + kBlock <= es.width - 1; bx += kBlock) {
      float best = kMinGradient2;
      int bu = -1, bv = -1;
      for (int v = by; v < by + kBlock; ++v) {
        const uchar* m = alMask_.ptr<uchar>(v);
        const float* gx = alGx_.ptr<float>(v);
        const float* gy = alGy_.ptr<float>(v);
        for (int u = bx; u < bx + kBlock; ++u) {
          const float g2 = gx[u] * gx[u] + gy[u] * gy[u];
          if (m[u] && g2 > best) {
            best = g2;
            bu = u;
            bv = v;
          }
        }
      }
      if (bu >= 0) alPoints_.emplace_back(static_cast<float>(bu), static_cast<float>(bv), alCur_(bv, bu));
    }
}

bool TwoFramePair::refine(const CameraModel& cam, const PairResult& r, const BufferedFrame& ref,
                          const RefineParams& rp, cv::Matx33d& h, double& corr, Pose2D& pose) {
  // Gauss-Newton (Levenberg-damped) on the reference pose (x, y, theta) at
  // about 160 px width, blurred to widen the basin, over the most textured
  // pixels of the current floor region; analytic Jacobian from the
  // reference's gradients (one pass over the points per iteration).
  const double f = std::min(1.0, 160.0 / curGray_.cols);
  const cv::Size es(std::max(8, static_cast<int>(std::lround(curGray_.cols * f))),
                    std::max(8, static_cast<int>(std::lround(curGray_.rows * f))));
  alignmentImage(curGray_, es, alCur_);
  selectAlignmentPoints(es);
  if (alPoints_.size() < 50) return false;
  alignmentImage(ref.gray, es, alRef_);
  cv::Sobel(alRef_, alGx_, CV_32F, 1, 0, 1, 0.5);
  cv::Sobel(alRef_, alGy_, CV_32F, 0, 1, 1, 0.5);
  const cv::Mat planes[3] = {alRef_, alGx_, alGy_};
  cv::merge(planes, 3, alRefPack_);

  const cv::Matx33d st = scaleMatrix(f) * scaleMatrix(maps_.scale());  // camera pixels -> alignment pixels
  const cv::Matx33d stInv = st.inv();
  auto inverse = [&](const cv::Vec3d& d) {  // current alignment pixel -> reference alignment pixel
    const Pose2D p{ref.pose.x_m + d[0], ref.pose.y_m + d[1], ref.pose.theta_rad + d[2]};
    return cv::Matx33d(st * groundHomography(cam, p, curPose_) * stInv).inv();
  };
  auto evaluate = [&](const cv::Vec3d& d) {
    constexpr double kEps = 1e-4;  // m, m, rad
    cv::Matx33d dh[3];
    for (int k = 0; k < 3; ++k) {
      cv::Vec3d lo = d, hi = d;
      lo[k] -= kEps;
      hi[k] += kEps;
      dh[k] = (inverse(hi) - inverse(lo)) * (0.5 / kEps);
    }
    return normalEquations(alPoints_, alRefPack_, inverse(d), dh);
  };
  cv::Vec3d d(0, 0, 0);
  NormalEquations e = evaluate(d);
  const double cost0 = e.cost;
  double lambda = 1e-3;
  for (int it = 0; it < 10; ++it) {
    cv::Matx33d a = e.a;
    for (int i = 0; i < 3; ++i) a(i, i) *= 1.0 + lambda;
    cv::Vec3d step;
    if (!cv::solve(a, -e.b, step, cv::DECOMP_CHOLESKY)) break;
    const NormalEquations en = evaluate(d + step);
      // A step below 0.05 mm and 0.003 deg changes no pixel that matters.
    const bool tiny = std::abs(step[0]) < 5e-5 && std::abs(step[1]) < 5e-5 && std::abs(step[2]) < 5e-5;
    if (!(en.cost < e.cost)) {
      // Refused below 0.2 mm and 0.01 deg (under a tenth of a pixel on the
      // near floor): the cost is flat there, the alignment has converged.
      if (std::abs(step[0]) < 2e-4 && std::abs(step[1]) < 2e-4 && std::abs(step[2]) < 2e-4) break;
      lambda *= 10;  // too long a step: damp and retry
      continue;
    }
    const bool settled = tiny || en.cost > e.cost * (1 - 1e-4);
    d += step;
    e = en;
    lambda = std::max(1e-6, lambda * 0.1);
    if (settled) break;
  }
  const double cost = e.cost;
  if (!(cost < cost0)) return false;
  const cv::Matx33d s = scaleMatrix(maps_.scale());
  const Pose2D p{ref.pose.x_m + d[0], ref.pose.y_m + d[1], ref.pose.theta_rad + d[2]};
  pose = p;
  h = s * groundHomography(cam, p, curPose_) * s.inv();
  // Largest change of floor points over a grid inside the aligned region, in
  // full-resolution pixels.
  const cv::Rect box = cv::boundingRect(floorMask_);
  const cv::Matx33d hoInv = r.odometryH.inv();
  double worst = 0;
  for (int i = 0; i <= 4; ++i)
    for (int j = 0; j <= 4; ++j) {
      const cv::Point2d q(box.x + box.width * i / 4.0, box.y + box.height * j / 4.0);
      const auto p0 = applyHomography(hoInv, q);
      const auto q2 = p0 ? applyHomography(h, *p0) : std::nullopt;
      if (!q2) return false;
      worst = std::max(worst, std::hypot(q2->x - q.x, q2->y - q.y));
    }
  corr = worst / maps_.scale();
  return corr <= rp.maxCorrection_px;
}

void TwoFramePair::validRegion(const CameraModel& cam, const cv::Matx33d& h, cv::Mat1b& out) const {
  // The reference's floor half-plane: working pixels p whose ray has a downward
  // component of at least 0.02 (about 10 m of floor at 0.2 m camera height):
  // z(R K^-1 S^-1 p) <= -0.02 is linear in p. Clip the image rectangle to it
  // (Sutherland-Hodgman, one edge) and map the polygon by h.
  const cv::Size ws = maps_.workingSize();
  out.create(ws);
  out.setTo(0);
  const cv::Matx33d k(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  const cv::Matx33d kinv = (scaleMatrix(maps_.scale()) * k).inv();
  const Eigen::Matrix3d r = cam.robotFromCamera();
  const cv::Vec3d row(r(2, 0), r(2, 1), r(2, 2));
  const cv::Vec3d line = kinv.t() * row;  // line . (u, v, 1) = ray z
  auto g = [&](const cv::Point2d& p) { return line[0] * p.x + line[1] * p.y + line[2] + 0.02; };
  const double w = ws.width - 1, hh = ws.height - 1;
  const std::vector<cv::Point2d> rect{{0, 0}, {w, 0}, {w, hh}, {0, hh}};
  std::vector<cv::Point2d> poly;
  for (size_t i = 0; i < rect.size(); ++i) {
    const cv::Point2d a = rect[i], b = rect[(i + 1) % rect.size()];
    const double ga = g(a), gb = g(b);
    if (ga <= 0) poly.push_back(a);
    if ((ga <= 0) != (gb <= 0)) poly.push_back(a + (b - a) * (ga / (ga - gb)));
  }
  if (poly.size() < 3) return;
  std::vector<cv::Point> mapped;
  mapped.reserve(poly.size());
  for (const auto& p : poly) {
    const auto q = applyHomography(h, p);
    if (!q || std::abs(q->x) > 1e6 || std::abs(q->y) > 1e6) return;
    mapped.emplace_back(static_cast<int>(std::lround(q->x)), static_cast<int>(std::lround(q->y)));
  }
  cv::fillConvexPoly(out, mapped, cv::Scalar(255));
}

void TwoFramePair::commit() {
  if (!havePose_) return;
  buffer_.push(curImage_, curGray_, curPose_, curT_, curSeq_);
  havePose_ = false;
}

}  // namespace sightline::two_frame
