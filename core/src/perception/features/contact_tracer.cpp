// Obstacle edges traced down to the floor contact (seed 004 sec. 3.1).
#include "sightline/perception/features/contact_tracer.hpp"

#include <opencv2/imgproc.hpp>

namespace sightline::features {

namespace {
bool countsAsObstacle(const ClassifiedFeature& f, const ContactParams& p) {
  return f.cls == FeatureClass::Obstacle || (p.aboveIsObstacle && f.cls == FeatureClass::Above);
}
}  // namespace

void ContactTracer::trace(const cv::Mat& gray, const std::vector<ClassifiedFeature>& features,
                          const ContactParams& p, std::vector<Contact>& contacts) {
  cv::GaussianBlur(gray, blurred_, cv::Size(5, 5), 1.2, 1.2, cv::BORDER_REPLICATE);
  double lo = p.cannyLow, hi = p.cannyHigh;
  if (lo > hi) std::swap(lo, hi);
  cv::Canny(blurred_, edges_, lo, hi, 3, true);
  // Floor features stop a trace (seed 004 sec. 3.1: "until the last edge pixels
  // or a ground point is found"). Only clear floor points count: the lowest
  // few centimetres of an obstacle also pass the beta test (their floor points
  // move by less than beta), and stopping there would cut the trace short of
  // the true contact.
  floorMask_.create(gray.size());
  floorMask_.setTo(0);
  for (const ClassifiedFeature& f : features)
    if (f.cls == FeatureClass::Floor && f.disagreement_m < p.floorStopFraction * f.threshold_m) cv::circle(floorMask_, f.curPx, p.floorStop_px, cv::Scalar(255), -1);
  contacts.clear();
  for (const ClassifiedFeature& f : features) {
    if (!countsAsObstacle(f, p)) continue;
    const Contact c = traceOne(cv::Point(cvRound(f.curPx.x), cvRound(f.curPx.y)), p);
    // Seed 004 sec. 3.1: obstacle points lie on or near an edge; an isolated
    // "obstacle" feature with no edge around it is most often a bad track on
    // a plain surface, so by default it gives no contact.
    if (c.traced || !p.requireEdge) contacts.push_back(c);
  }
}

Contact ContactTracer::traceOne(const cv::Point& start, const ContactParams& p) const {
  Contact c;
  c.featurePx = start;
  c.contactPx = start;
  const int W = edges_.cols, H = edges_.rows;
  // The edge pixel in the window nearest to the feature (rows weigh less:
  // the window is tall because vertical borders have gaps).
  int best = -1, bu = 0, bv = 0;
  for (int v = std::max(0, start.y - p.windowHalfH_px); v <= std::min(H - 1, start.y + p.windowHalfH_px); ++v) {
    const uchar* e = edges_.ptr<uchar>(v);
    for (int u = std::max(0, start.x - p.windowHalfW_px); u <= std::min(W - 1, start.x + p.windowHalfW_px); ++u) {
      if (!e[u]) continue;
      const int du = u - start.x, dv = v - start.y;
      const int d = 4 * du * du + dv * dv;
      if (best < 0 || d < best) best = d, bu = u, bv = v;
    }
  }
  if (best < 0) return c;
  c.traced = true;
  int u = bu, v = bv;
  // Follow the edge down: the next edge pixel within `gapRows` rows, drifting
  // at most two columns per row (slanted corners), nearest to the current column.
  for (;;) {
    bool found = false;
    for (int dv = 1; dv <= p.gapRows && v + dv < H && !found; ++dv) {
      const uchar* e = edges_.ptr<uchar>(v + dv);
      for (int k = 0; k <= 2 * dv && !found; ++k)
        for (int s : {-1, 1}) {
          const int uu = u + s * k;
          if (uu < 0 || uu >= W || !e[uu]) continue;
          u = uu;
          v += dv;
          found = true;
          break;
        }
    }
    if (!found) break;
    if (floorMask_(v, u)) {
      c.stoppedAtFloorFeature = true;
      break;
    }
  }
  if (v >= c.contactPx.y) c.contactPx = {u, v};
  return c;
}

void ContactTracer::evidence(const std::vector<ClassifiedFeature>& features, const std::vector<Contact>& contacts,
                             const ContactParams& p, cv::Mat1f& map, cv::Mat1b& labels) {
  labels.create(edges_.size());
  labels.setTo(kLabelNeutral);
  for (const ClassifiedFeature& f : features)
    if (f.cls == FeatureClass::Floor) cv::circle(labels, f.curPx, p.floorSupport_px, cv::Scalar(kLabelFloor), -1);
  // Obstacle above each contact in its column band (drawn last: obstacle wins).
  for (const Contact& c : contacts) {
    const int u0 = std::max(0, c.contactPx.x - p.bandHalf_px);
    const int u1 = std::min(labels.cols - 1, c.contactPx.x + p.bandHalf_px);
    const int v1 = std::min(labels.rows - 1, c.contactPx.y);
    if (u1 >= u0 && v1 >= 0) labels(cv::Rect(u0, 0, u1 - u0 + 1, v1 + 1)).setTo(kLabelObstacle);
  }
  map.create(labels.size());
  for (int v = 0; v < labels.rows; ++v) {
    const uchar* l = labels.ptr<uchar>(v);
    float* m = map.ptr<float>(v);
    for (int u = 0; u < labels.cols; ++u) m[u] = l[u] == kLabelObstacle ? 1.0f : 0.0f;
  }
}

}  // namespace sightline::features
