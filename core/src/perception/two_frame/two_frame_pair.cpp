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

void TwoFramePair::updateFloorMask(const CameraModel& cam, double maxRange_m) {
  const cv::Size ws = maps_.workingSize();
  if (floorMask_.size() == ws && maskRange_ == maxRange_m) return;
  maskRange_ = maxRange_m;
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
  const cv::Size before = maps_.workingSize();
  const double beforeScale = maps_.scale();
  maps_.update(cam, scale);
  if (maps_.workingSize() != before || maps_.scale() != beforeScale) buffer_.clear();
  updateFloorMask(cam, rp.maxRange_m);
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

double TwoFramePair::alignmentCost(const cv::Matx33d& h, cv::Mat1f& residual) {
  // Warp the reference onto the current frame by h; residual on the floor mask.
  cv::warpPerspective(alRef_, alWarp_, cv::Mat(h), alCur_.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::subtract(alWarp_, alCur_, residual);
  cv::multiply(residual, alMask_, residual);
  return residual.dot(residual) / std::max(1.0, alCount_);
}

bool TwoFramePair::refine(const CameraModel& cam, const PairResult& r, const BufferedFrame& ref,
                          const RefineParams& rp, cv::Matx33d& h, double& corr, Pose2D& pose) {
  // Gauss-Newton on the reference pose (x, y, theta) at about 160 px width,
  // blurred to widen the basin; numeric Jacobian of the photometric residual.
  const double f = std::min(1.0, 160.0 / curGray_.cols);
  const cv::Size es(std::max(8, static_cast<int>(std::lround(curGray_.cols * f))),
                    std::max(8, static_cast<int>(std::lround(curGray_.rows * f))));
  cv::resize(curGray_, alTmp_, es, 0, 0, cv::INTER_AREA);
  alTmp_.convertTo(alCur_, CV_32F);
  cv::GaussianBlur(alCur_, alCur_, cv::Size(5, 5), 1.2);
  cv::resize(ref.gray, alTmp_, es, 0, 0, cv::INTER_AREA);
  alTmp_.convertTo(alRef_, CV_32F);
  cv::GaussianBlur(alRef_, alRef_, cv::Size(5, 5), 1.2);
  cv::resize(floorMask_, alTmp_, es, 0, 0, cv::INTER_NEAREST);
  alTmp_.convertTo(alMask_, CV_32F, 1.0 / 255.0);
  alCount_ = cv::sum(alMask_)[0];
  if (alCount_ < 100) return false;

  const cv::Matx33d st = scaleMatrix(f) * scaleMatrix(maps_.scale());  // camera pixels -> alignment pixels
  const cv::Matx33d stInv = st.inv();
  auto homography = [&](const cv::Vec3d& d) {
    const Pose2D p{ref.pose.x_m + d[0], ref.pose.y_m + d[1], ref.pose.theta_rad + d[2]};
    return cv::Matx33d(st * groundHomography(cam, p, curPose_) * stInv);
  };
  const cv::Vec3d eps(0.002, 0.002, 0.002);  // m, m, rad
  cv::Vec3d d(0, 0, 0);
  const double cost0 = alignmentCost(homography(d), alRes_);
  double cost = cost0;
  for (int it = 0; it < 6; ++it) {
    for (int k = 0; k < 3; ++k) {
      cv::Vec3d dk = d;
      dk[k] += eps[k];
      alignmentCost(homography(dk), alJ_[k]);
      cv::subtract(alJ_[k], alRes_, alJ_[k]);
      alJ_[k] *= 1.0 / eps[k];
    }
    cv::Matx33d a;
    cv::Vec3d b;
    for (int i = 0; i < 3; ++i) {
      b[i] = -alJ_[i].dot(alRes_);
      for (int j = i; j < 3; ++j) a(i, j) = a(j, i) = alJ_[i].dot(alJ_[j]);
    }
    for (int i = 0; i < 3; ++i) a(i, i) *= 1.0 + 1e-3;  // Levenberg damping
    cv::Vec3d step;
    if (!cv::solve(a, b, step, cv::DECOMP_CHOLESKY)) break;
    const cv::Vec3d dn = d + step;
    const double c = alignmentCost(homography(dn), alJ_[0]);
    if (!(c < cost)) break;
    d = dn;
    cost = c;
    std::swap(alRes_, alJ_[0]);
    if (std::abs(step[0]) < 1e-4 && std::abs(step[1]) < 1e-4 && std::abs(step[2]) < 1e-4) break;
  }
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
