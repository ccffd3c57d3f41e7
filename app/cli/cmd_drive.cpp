// sightline-cli drive: connect to a robot, drive at (v, w) for a while, stop,
// disconnect; one JSON line per odometry update on stdout. The command goes
// through the same ControlLoop and Arbiter (manual mode) as the GUI and `run`.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/pipeline/control_loop.hpp"
#include "sightline/robot/link_factory.hpp"

namespace sightline::cli {
namespace {

// Drives at (v, w) for the duration through the ControlLoop, then stops and waits for the
// robot to report standing still; odometry as JSON lines on stdout. 0, or 3 when the link is lost.
int driveAndStop(const std::shared_ptr<RobotLink>& link, double v, double w, double duration_s) {
  const double t0 = monotonicSeconds();
  double lastPrinted = -1;
  auto printNew = [&] {
    const auto o = link->latestOdometry();
    if (!o || o->t_s == lastPrinted) return std::optional<Odometry>{};
    lastPrinted = o->t_s;
    std::printf("{\"t_s\":%.3f,\"x_m\":%.4f,\"y_m\":%.4f,\"theta_rad\":%.4f,\"v_mps\":%.4f,\"w_radps\":%.4f}\n",
                o->t_s - t0, o->pose.x_m, o->pose.y_m, o->pose.theta_rad, o->twist.v_mps, o->twist.w_radps);
    std::fflush(stdout);
    return o;
  };
  ControlLoop loop;  // 20 Hz, sends whatever the arbiter decides
  Arbiter::Limits lim;  // the operator asked for these speeds: the arbiter must not cut them
  lim.maxV_mps = std::max(lim.maxV_mps, std::abs(v));
  lim.maxW_radps = std::max(lim.maxW_radps, std::abs(w));
  loop.setLimits(lim);
  loop.setLink(link);
  loop.setMode(DriveMode::Manual);
  loop.start();
  auto lost = [&] {
    const auto s = link->status();
    if (s.state == LinkState::Connected) return false;
    std::fprintf(stderr, "sightline-cli drive: error: link lost (%s): %s\n", toString(s.state), s.error.c_str());
    loop.stop();
    link->disconnect();
    return true;
  };
  // Drive: the operator input is renewed well within the arbiter's stale time.
  while (monotonicSeconds() - t0 < duration_s) {
    loop.operatorCommand({v, w});
    printNew();
    if (lost()) return 3;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // Stop and wait (up to 3 s) until the robot reports standing still.
  const double tStop = monotonicSeconds();
  int still = 0;
  while (monotonicSeconds() - tStop < 3.0 && still < 2) {
    loop.operatorCommand({});
    if (const auto o = printNew()) still = (std::abs(o->twist.v_mps) < 0.005 && std::abs(o->twist.w_radps) < 0.01) ? still + 1 : 0;
    if (lost()) return 3;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  loop.stop();  // one last zero command
  link->disconnect();
  if (still < 2) return fail("drive", "the robot did not report standing still within 3 s of the stop");
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{"Drive a robot at a fixed speed for a duration and print its odometry as JSON lines", "drive"};
  std::string uri, protocolName;
  double v = 0, w = 0, duration_s = 0, connectTimeout_s = 5.0;
  int lostMs = 500;
  robot::ProtocolConfig pc;
  app.add_option("--link", uri, "serial:/dev/ttyUSB0?baud=38400 | tcp://HOST:PORT | udp://HOST:PORT?bind=N | ws://HOST:PORT")
      ->required();
  app.add_option("--protocol", protocolName, "arcos | line | rosbridge")
      ->required()
      ->check(CLI::IsMember({"arcos", "line", "rosbridge"}));
  app.add_option("--v", v, "forward speed, m/s")->check(CLI::Range(-3.0, 3.0));
  app.add_option("--w", w, "turn rate, rad/s (counter-clockwise +)")->check(CLI::Range(-10.0, 10.0));
  app.add_option("--duration-s", duration_s, "how long to drive")->required()->check(CLI::Range(0.0, 3600.0));
  app.add_option("--connect-timeout-s", connectTimeout_s, "give up connecting/syncing after this long")
      ->check(CLI::Range(0.5, 60.0));
  app.add_option("--lost-ms", lostMs, "link counts as lost after this long without a packet")
      ->check(CLI::Range(100, 10000));
  app.add_flag("--vel2", pc.arcos.useVel2, "ARCOS: send wheel speeds (VEL2) instead of VEL + RVEL");
  app.add_option("--wheel-radius-m", pc.line.wheelRadius_m, "line: wheel radius")->check(CLI::Range(0.005, 1.0));
  app.add_option("--track-m", pc.line.trackWidth_m, "line: distance between the wheels")->check(CLI::Range(0.02, 3.0));
  app.add_option("--ticks-per-rev", pc.line.ticksPerRev, "line: encoder ticks per wheel turn")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--pid-rate-hz", pc.line.pidRate_hz, "line: the board's PID loop rate")->check(CLI::Range(1.0, 1000.0));
  app.add_option("--startup-wait-s", pc.line.startupWait_s, "line: wait after opening (board reset)")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--cmd-topic", pc.rosbridge.cmdTopic, "rosbridge: Twist topic");
  app.add_option("--odom-topic", pc.rosbridge.odomTopic, "rosbridge: Odometry topic");
  app.add_flag("--ros2", pc.rosbridge.ros2TypeNames, "rosbridge: ROS 2 type names (geometry_msgs/msg/Twist)");
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  const auto protocol = robot::parseProtocol(protocolName);
  robot::LinkOptions opt;
  opt.connectTimeout_s = connectTimeout_s;
  opt.lostTimeout_s = lostMs / 1000.0;
  opt.autoReconnect = false;  // a finite drive reports a loss instead of waiting for the robot
  std::string err;
  std::shared_ptr<RobotLink> link = robot::makeRobotLink(uri, *protocol, pc, opt, err);
  if (!link) return fail("drive", err);
  if (!link->connect(err)) return fail("drive", err);
  const auto st0 = link->status();
  std::fprintf(stderr, "drive: connected to %s on %s\n", st0.robotName.c_str(), st0.link.c_str());

  return driveAndStop(link, v, w, duration_s);
}

Register reg({"drive", "drive a robot (arcos | line | rosbridge link) at v, w for a duration; odometry as JSON", run});

}  // namespace
}  // namespace sightline::cli
