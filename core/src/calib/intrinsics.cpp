#include "sightline/calib/intrinsics.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

namespace sightline::calib {

const char* toString(ViewVerdict v) {
  switch (v) {
    case ViewVerdict::Kept: return "kept";
    case ViewVerdict::NoBoard: return "no board found";
    case ViewVerdict::Blurred: return "blurred";
    case ViewVerdict::Duplicate: return "near-duplicate of a kept view";
    case ViewVerdict::WrongSize: return "image size differs from the first view";
    case ViewVerdict::Unreadable: return "unreadable";
  }
  return "?";
}

namespace {
// Mean corner distance, the board's 180-degree relabelling (corner order
// reversed) counted as the same view.
double meanCornerShift_px(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  double same = 0, reversed = 0;
  const size_t n = a.size();
  for (size_t i = 0; i < n; ++i) {
    same += cv::norm(a[i] - b[i]);
    reversed += cv::norm(a[i] - b[n - 1 - i]);
  }
  return std::min(same, reversed) / static_cast<double>(n);
}
}  // namespace

IntrinsicsCalibrator::IntrinsicsCalibrator(BoardSpec board, IntrinsicsOptions opt) : board_(board), opt_(opt) {}

void IntrinsicsCalibrator::addUnreadable(const std::string& name) {
  ViewRecord r;
  r.name = name;
  r.verdict = ViewVerdict::Unreadable;
  views_.push_back(std::move(r));
}

const ViewRecord& IntrinsicsCalibrator::addView(const std::string& name, const cv::Mat& image) {
  return record(screenView(name, image));
}

const ViewRecord& IntrinsicsCalibrator::record(ViewRecord view) {
  // The first readable image fixes the size every later view must have.
  if (size_.empty() && !view.imageSize.empty() && view.verdict != ViewVerdict::WrongSize) size_ = view.imageSize;
  return views_.emplace_back(std::move(view));
}

ViewRecord IntrinsicsCalibrator::screenView(const std::string& name, const cv::Mat& image) const {
  ViewRecord r;
  r.name = name;
  if (image.empty()) {
    r.verdict = ViewVerdict::Unreadable;
    return r;
  }
  r.imageSize = image.size();
  const cv::Size size = size_.empty() ? image.size() : size_;
  if (image.size() != size) {
    r.verdict = ViewVerdict::WrongSize;
    return r;
  }
  auto found = detectBoard(image, board_);
  if (found) r.grid = fullGridCorners(*found, board_);
  if (!found || r.grid.empty()) {
    r.verdict = ViewVerdict::NoBoard;
    return r;
  }
  r.corners = std::move(found->corners);
  r.ids = std::move(found->ids);
  r.params = viewParams(r.grid, board_, size);
  r.edgeWidth_px = boardEdgeWidth_px(image, board_, r.grid);
  r.verdict = ViewVerdict::Kept;
  if (!(r.edgeWidth_px <= opt_.maxEdgeWidth_px)) {
    r.verdict = ViewVerdict::Blurred;
  } else {
    const double minShift_px = opt_.minCornerShift * std::hypot(size.width, size.height);
    for (const auto& k : views_)
      if (k.verdict == ViewVerdict::Kept && meanCornerShift_px(k.grid, r.grid) < minShift_px) {
        r.verdict = ViewVerdict::Duplicate;
        break;
      }
  }
  return r;
}

int IntrinsicsCalibrator::keptCount() const {
  return static_cast<int>(std::count_if(views_.begin(), views_.end(),
                                        [](const ViewRecord& v) { return v.verdict == ViewVerdict::Kept; }));
}

Coverage IntrinsicsCalibrator::coverage() const {
  Coverage c;
  bool any = false;
  for (const auto& v : views_) {
    if (v.verdict != ViewVerdict::Kept) continue;
    const ViewParams& p = v.params;
    if (!any) c.min = c.max = p;
    any = true;
    c.min = {std::min(c.min.x, p.x), std::min(c.min.y, p.y), std::min(c.min.size, p.size),
             std::min(c.min.skew, p.skew)};
    c.max = {std::max(c.max.x, p.x), std::max(c.max.y, p.y), std::max(c.max.size, p.size),
             std::max(c.max.skew, p.skew)};
  }
  if (!any) return c;
  // The spans ROS camera_calibration asks for before it calls a figure covered.
  c.x = std::min(1.0, (c.max.x - c.min.x) / 0.7);
  c.y = std::min(1.0, (c.max.y - c.min.y) / 0.7);
  c.size = std::min(1.0, (c.max.size - c.min.size) / 0.4);
  c.skew = std::min(1.0, (c.max.skew - c.min.skew) / 0.5);
  return c;
}

bool IntrinsicsCalibrator::calibrate(const std::string& cameraName, IntrinsicsResult& out, std::string& error) const {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  std::vector<std::string> names;
  const std::vector<cv::Point3f> all = board_.objectPoints();
  for (const auto& v : views_) {
    if (v.verdict != ViewVerdict::Kept) continue;
    auto& o = obj.emplace_back();
    for (const int id : v.ids) o.push_back(all[static_cast<size_t>(id)]);
    img.push_back(v.corners);
    names.push_back(v.name);
  }
  if (static_cast<int>(img.size()) < opt_.minViews) {
    error = "only " + std::to_string(img.size()) + " usable board view(s) of " + std::to_string(views_.size()) +
            " input(s); at least " + std::to_string(opt_.minViews) + " are needed";
    return false;
  }
  cv::Mat K, D, perView;
  std::vector<cv::Mat> rvecs, tvecs;
  double rms = 0;
  try {
    rms = cv::calibrateCamera(obj, img, size_, K, D, rvecs, tvecs, cv::noArray(), cv::noArray(), perView, 0,
                              cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-9));
  } catch (const cv::Exception& e) {
    error = std::string("calibration failed: ") + e.what();
    return false;
  }
  if (!std::isfinite(rms) || K.at<double>(0, 0) <= 0 || K.at<double>(1, 1) <= 0) {
    error = "calibration did not converge (are the views varied enough?)";
    return false;
  }
  CameraModel& c = out.camera;
  c.name = cameraName;
  c.width = size_.width;
  c.height = size_.height;
  c.fx = K.at<double>(0, 0);
  c.fy = K.at<double>(1, 1);
  c.cx = K.at<double>(0, 2);
  c.cy = K.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) c.dist[i] = D.at<double>(i);
  out.rms_px = rms;
  out.viewNames = names;
  out.viewRms_px.clear();
  for (int i = 0; i < perView.rows; ++i) out.viewRms_px.push_back(perView.at<double>(i));
  return true;
}

}  // namespace sightline::calib
