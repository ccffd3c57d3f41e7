#include "sightline/robot/rosbridge.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

namespace sightline::robot {
namespace rosbridge {

using nlohmann::json;

std::string advertise(const std::string& topic, const std::string& type) {
  return json{{"op", "advertise"}, {"topic", topic}, {"type", type}}.dump();
}
std::string subscribe(const std::string& topic, const std::string& type) {
  return json{{"op", "subscribe"}, {"topic", topic}, {"type", type}}.dump();
}
std::string unadvertise(const std::string& topic) { return json{{"op", "unadvertise"}, {"topic", topic}}.dump(); }

std::string publishTwist(const std::string& topic, const Twist& t) {
  // NaN/Inf would be sent as null, which a ROS node rejects: send zero instead.
  const double v = std::isfinite(t.v_mps) ? t.v_mps : 0.0, w = std::isfinite(t.w_radps) ? t.w_radps : 0.0;
  json msg = {{"linear", {{"x", v}, {"y", 0.0}, {"z", 0.0}}}, {"angular", {{"x", 0.0}, {"y", 0.0}, {"z", w}}}};
  return json{{"op", "publish"}, {"topic", topic}, {"msg", msg}}.dump();
}

namespace {
// A finite number at j[k], or nullopt (missing, null = NaN on the wire, wrong type).
std::optional<double> num(const json& j, const char* k) {
  if (!j.is_object()) return std::nullopt;
  const auto it = j.find(k);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  const double v = it->get<double>();
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}
const json* obj(const json& j, const char* k) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(k);
  if (it == j.end() || !it->is_object()) return nullptr;
  return &*it;
}
}  // namespace

std::optional<OdomMessage> parseOdometry(const std::string& text, const std::string& topic, std::string* why) {
  auto refuse = [why](std::string reason) {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  if (text.size() > kMaxMessageBytes)
    return refuse("message of " + std::to_string(text.size()) + " bytes exceeds the " +
                  std::to_string(kMaxMessageBytes) + "-byte limit");
  // The parser callback sees every object / array start with its depth; one
  // too deep is discarded before it is built (no tree of a million levels).
  bool tooDeep = false;
  const json::parser_callback_t depthGuard = [&tooDeep](int depth, json::parse_event_t ev, json&) {
    if ((ev == json::parse_event_t::object_start || ev == json::parse_event_t::array_start) &&
        depth >= kMaxJsonDepth) {
      tooDeep = true;
      return false;
    }
    return !tooDeep;
  };
  const json j = json::parse(text, depthGuard, /*allow_exceptions=*/false);
  if (tooDeep) return refuse("JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  if (j.is_discarded()) return refuse("not valid JSON");
  if (!j.is_object()) return std::nullopt;
  const auto op = j.find("op");
  const auto tp = j.find("topic");
  if (op == j.end() || !op->is_string() || *op != "publish") return std::nullopt;
  if (tp == j.end() || !tp->is_string() || *tp != topic) return std::nullopt;
  const json* msg = obj(j, "msg");
  if (!msg) return std::nullopt;
  const json* pose1 = obj(*msg, "pose");
  const json* pose = pose1 ? obj(*pose1, "pose") : nullptr;
  const json* pos = pose ? obj(*pose, "position") : nullptr;
  const json* ori = pose ? obj(*pose, "orientation") : nullptr;
  if (!pos || !ori) return std::nullopt;
  const auto x = num(*pos, "x"), y = num(*pos, "y");
  const auto qx = num(*ori, "x"), qy = num(*ori, "y"), qz = num(*ori, "z"), qw = num(*ori, "w");
  if (!x || !y || !qx || !qy || !qz || !qw) return std::nullopt;
  OdomMessage m;
  m.pose.x_m = *x;
  m.pose.y_m = *y;
  // Yaw of the quaternion in the form that does not assume |q| = 1 (for a unit
  // one, w² + x² - y² - z² = 1 - 2(y² + z²)): a scale cancels in atan2. The
  // components are divided by the largest first, so finite ones like 1e200 no
  // longer overflow to inf - inf = NaN (seen writing fuzz_rosbridge's check). The zero
  // quaternion, which some drivers send for "no orientation", reads as yaw 0.
  const double big = std::max({std::fabs(*qx), std::fabs(*qy), std::fabs(*qz), std::fabs(*qw)});
  if (big > 0) {
    const double sx = *qx / big, sy = *qy / big, sz = *qz / big, sw = *qw / big;
    m.pose.theta_rad = std::atan2(2.0 * (sw * sz + sx * sy), sw * sw + sx * sx - sy * sy - sz * sz);
  }
  if (const json* tw1 = obj(*msg, "twist"))
    if (const json* tw = obj(*tw1, "twist")) {
      const json* lin = obj(*tw, "linear");
      const json* ang = obj(*tw, "angular");
      if (lin && ang) {
        m.twist.v_mps = num(*lin, "x").value_or(0.0);
        m.twist.w_radps = num(*ang, "z").value_or(0.0);
      }
    }
  if (const json* h = obj(*msg, "header")) {
    if (const json* st = obj(*h, "stamp")) {
      // ROS 1: secs/nsecs; ROS 2: sec/nanosec.
      const auto s = num(*st, "secs") ? num(*st, "secs") : num(*st, "sec");
      const auto ns = num(*st, "nsecs") ? num(*st, "nsecs") : num(*st, "nanosec");
      if (s) m.stamp_s = *s + ns.value_or(0.0) * 1e-9;
    }
    if (const auto f = h->find("frame_id"); f != h->end() && f->is_string()) m.frameId = f->get<std::string>();
  }
  if (const auto c = msg->find("child_frame_id"); c != msg->end() && c->is_string())
    m.childFrameId = c->get<std::string>();
  return m;
}

}  // namespace rosbridge

RosbridgeSession::RosbridgeSession(RosbridgeConfig cfg) : cfg_(std::move(cfg)) {}

void RosbridgeSession::send(const std::string& s) { out_.emplace_back(s.begin(), s.end()); }

void RosbridgeSession::start(double) {
  out_.clear();
  odom_.reset();
  cmd_ = {};
  commanded_ = false;
  lastPacket_ = -1;
  lastPublish_ = -1e9;
  rejected_ = 0;
  lastRejection_.clear();
  started_ = true;
  const std::string twistType = cfg_.ros2TypeNames ? "geometry_msgs/msg/Twist" : "geometry_msgs/Twist";
  const std::string odomType = cfg_.ros2TypeNames ? "nav_msgs/msg/Odometry" : "nav_msgs/Odometry";
  send(rosbridge::advertise(cfg_.cmdTopic, twistType));  // advertise before publishing
  send(rosbridge::subscribe(cfg_.odomTopic, odomType));
}

void RosbridgeSession::onBytes(const std::uint8_t* p, std::size_t n, double now_s) {
  if (!started_) return;
  std::string why;
  std::optional<rosbridge::OdomMessage> m;
  if (n > rosbridge::kMaxMessageBytes)  // refused before it is even copied
    why = "message of " + std::to_string(n) + " bytes exceeds the " + std::to_string(rosbridge::kMaxMessageBytes) +
          "-byte limit";
  else
    m = rosbridge::parseOdometry(std::string(reinterpret_cast<const char*>(p), n), cfg_.odomTopic, &why);
  if (!m) {
    if (!why.empty()) {
      ++rejected_;
      lastRejection_ = why;
    }
    return;
  }
  lastPacket_ = now_s;
  Odometry o;
  o.t_s = now_s;  // Sightline's clock; the header stamp is another machine's clock
  o.pose = m->pose;
  o.twist = m->twist;
  odom_ = o;
  frameId_ = m->frameId;
}

void RosbridgeSession::tick(double now_s) {
  if (!started_ || !commanded_) return;
  if ((cmd_.v_mps != 0 || cmd_.w_radps != 0) && now_s - lastPublish_ >= cfg_.keepAlive_s) {
    send(rosbridge::publishTwist(cfg_.cmdTopic, cmd_));
    lastPublish_ = now_s;
  }
}

void RosbridgeSession::setCommand(const Twist& cmd, double now_s) {
  if (!started_) return;
  if (!std::isfinite(cmd.v_mps) || !std::isfinite(cmd.w_radps)) return;
  if (commanded_ && cmd == cmd_) return;
  cmd_ = cmd;
  commanded_ = true;
  send(rosbridge::publishTwist(cfg_.cmdTopic, cmd_));
  lastPublish_ = now_s;
}

void RosbridgeSession::estop(double now_s) { setCommand(Twist{}, now_s); }

void RosbridgeSession::beginClose(double) {
  if (!started_) return;
  cmd_ = {};
  send(rosbridge::publishTwist(cfg_.cmdTopic, cmd_));
  send(rosbridge::unadvertise(cfg_.cmdTopic));
}

void RosbridgeSession::finishClose(double) { started_ = false; }

std::vector<Bytes> RosbridgeSession::takeOutgoing() {
  std::vector<Bytes> o;
  o.swap(out_);
  return o;
}

void RosbridgeSession::fillStatus(RobotStatus& s) const {
  s.robotName = frameId_.empty() ? "rosbridge" : "rosbridge (" + frameId_ + ")";
  s.motorsEnabled = ready();
  s.detail = ready() ? "rosbridge receiving " + cfg_.odomTopic : "rosbridge waiting for " + cfg_.odomTopic;
  if (rejected_ > 0)
    s.detail += " (" + std::to_string(rejected_) + " messages discarded, last: " + lastRejection_ + ")";
}

}  // namespace sightline::robot
