// Writers of a closed-loop run: summary.json, trajectory.csv, trajectory.png.
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sightline/eval/closed_loop.hpp"

namespace sightline::eval {

std::string ClosedLoopRecorder::writeSummaryJson(const std::string& path, double wall_s) const {
  const ClosedLoopSummary s = summary(wall_s);
  nlohmann::ordered_json j;
  j["sim_minutes"] = s.sim_minutes;
  j["collisions"] = s.collisions;
  j["first_collision_s"] = s.first_collision_s ? nlohmann::ordered_json(*s.first_collision_s) : nullptr;
  j["contact_s"] = s.contact_s;
  j["distance_m"] = s.distance_m;
  j["mean_speed_mps"] = s.mean_speed_mps;
  j["max_speed_mps"] = s.max_speed_mps;
  j["min_clearance_m"] = s.min_clearance_m;
  j["stuck_s"] = s.stuck_s;
  j["coverage_fraction"] = s.coverage_fraction;
  j["wall_s"] = s.wall_s;
  nlohmann::ordered_json causes = nlohmann::ordered_json::array();
  for (const CollisionCause& c : s.causes)
    causes.push_back({{"t_s", c.t_s}, {"x_m", c.robot.x()}, {"y_m", c.robot.y()}, {"obstacle", c.obstacle},
                      {"hit_x_m", c.hit.x()}, {"hit_y_m", c.hit.y()}, {"in_view", c.inView}, {"in_map", c.inMap},
                      {"cause", c.cause}});
  j["collision_causes"] = causes;
  std::ofstream f(path);
  if (!f) return "cannot write '" + path + "'";
  f << j.dump(2) << "\n";
  return f ? std::string() : "cannot write '" + path + "'";
}

std::string ClosedLoopRecorder::writeTrajectoryCsv(const std::string& path) const {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return "cannot write '" + path + "'";
  std::fprintf(f, "t_s,x_m,y_m,theta_rad,v_mps,w_radps,mode,planner\n");
  for (const auto& s : samples_)
    std::fprintf(f, "%.3f,%.5f,%.5f,%.5f,%.4f,%.4f,%s,%s\n", s.t_s, s.pose.x_m, s.pose.y_m, s.pose.theta_rad,
                 s.velocity.v_mps, s.velocity.w_radps, name(s.mode).c_str(), name(s.planner).c_str());
  const bool ok = std::fclose(f) == 0;
  return ok ? std::string() : "cannot write '" + path + "'";
}

std::string ClosedLoopRecorder::writeTrajectoryPng(const std::string& path) const {
  const double extent_m = std::max(cols_, rows_) * cfg_.cell_m;
  const double scale = std::clamp(900.0 / extent_m, 20.0, 200.0);  // pixels per metre
  const int margin = 20;
  const int W = static_cast<int>(cols_ * cfg_.cell_m * scale) + 2 * margin;
  const int H = static_cast<int>(rows_ * cfg_.cell_m * scale) + 2 * margin;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double x, double y) {  // world metres -> pixel, y up
    return cv::Point(static_cast<int>(margin + (x - minX_) * scale), static_cast<int>(H - margin - (y - minY_) * scale));
  };
  const auto cellPx = static_cast<int>(std::ceil(cfg_.cell_m * scale));
  for (int i = 0; i < cols_ * rows_; ++i) {
    if (!cellReachable_[i]) continue;
    const cv::Point p = px(minX_ + (i % cols_) * cfg_.cell_m, minY_ + (i / cols_ + 1) * cfg_.cell_m);
    const cv::Scalar c = cellVisited_[i] ? cv::Scalar(200, 235, 200) : cv::Scalar(238, 238, 238);
    cv::rectangle(img, cv::Rect(p.x, p.y, cellPx, cellPx), c, cv::FILLED);
  }
  const cv::Scalar ink(60, 60, 60);
  for (const auto& w : world_.walls) cv::line(img, px(w.a.x(), w.a.y()), px(w.b.x(), w.b.y()), ink, 3, cv::LINE_AA);
  for (const auto& b : world_.boxes) {
    const cv::RotatedRect rr(px(b.centre.x(), b.centre.y()), cv::Size2f(b.sx_m * scale, b.sy_m * scale),
                             static_cast<float>(-b.yaw_rad * 180.0 / M_PI));
    cv::Point2f v[4];
    rr.points(v);
    std::vector<cv::Point> poly(v, v + 4);
    cv::fillConvexPoly(img, poly, ink, cv::LINE_AA);
  }
  for (const auto& c : world_.cylinders)
    cv::circle(img, px(c.centre.x(), c.centre.y()), std::max(1, static_cast<int>(c.radius_m * scale)), ink, cv::FILLED);
  for (const auto& b : world_.balls)
    cv::circle(img, px(b.centre.x(), b.centre.y()), std::max(1, static_cast<int>(b.radius_m * scale)), ink, cv::FILLED);
  std::vector<cv::Point> trail;
  for (const auto& s : samples_) trail.push_back(px(s.pose.x_m, s.pose.y_m));
  if (trail.size() >= 2) cv::polylines(img, trail, false, cv::Scalar(200, 90, 20), 2, cv::LINE_AA);
  if (!trail.empty()) {
    cv::circle(img, trail.front(), std::max(3, static_cast<int>(radius_m_ * scale)), cv::Scalar(40, 160, 40), 2, cv::LINE_AA);
    cv::circle(img, trail.back(), 4, cv::Scalar(200, 90, 20), cv::FILLED);
  }
  for (const auto& c : collisionAt_) {
    const cv::Point p = px(c.x(), c.y());
    cv::drawMarker(img, p, cv::Scalar(0, 0, 230), cv::MARKER_TILTED_CROSS, 16, 3, cv::LINE_AA);
  }
  char legend[160];
  std::snprintf(legend, sizeof legend, "path (blue), start (green), collisions (red x): %zu, %.1f m, %.0f s",
                collisionAt_.size(), distance_m_, samples_.empty() ? 0.0 : samples_.back().t_s);
  cv::putText(img, legend, cv::Point(margin, 14), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  try {
    if (!cv::imwrite(path, img)) return "cannot write '" + path + "'";
  } catch (const cv::Exception& e) {
    return "cannot write '" + path + "': " + e.what();
  }
  return {};
}

}  // namespace sightline::eval
