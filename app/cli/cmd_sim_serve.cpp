// sightline-cli sim-serve: the simulated robot alone, served as ARCOS on
// loopback so that any ARCOS client (sightline-cli drive, ARIA) can drive it.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <thread>

#include "cli_util.hpp"
#include "command.hpp"
#include "sightline/sim/arcos_server.hpp"
#include "sightline/sim/world.hpp"

namespace sightline::cli {
namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

int run(int argc, char** argv) {
  CLI::App app{"Run the simulated robot alone as an ARCOS server on 127.0.0.1 (like MobileSim)", "sim-serve"};
  std::string scenario;
  int port = 8101, watchdogMs = 1000;
  double duration_s = 0, report_s = 0;
  unsigned long long seed = 1;
  addScenarioOption(app, scenario);
  app.add_option("--port", port, "TCP port on 127.0.0.1 (0 = any free port, printed at start)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--watchdog-ms", watchdogMs, "stop the robot when no command arrives for this long")
      ->check(CLI::Range(100, 60000));
  app.add_option("--duration-s", duration_s, "exit after this long (0 = until Ctrl-C)")->check(CLI::Range(0.0, 1e6));
  app.add_option("--report-s", report_s, "print the true robot state as a JSON line this often (0 = never)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--seed", seed, "odometry noise seed");
  if (const int rc = parseArgs(app, argc, argv); rc >= 0) return rc;
  std::string err;
  auto sc = loadScenario(scenario, err);
  if (!sc) return fail("sim-serve", err);
  auto simulation = std::make_shared<sim::Simulation>(*sc, seed);
  sim::ArcosServerConfig cfg;
  cfg.port = static_cast<std::uint16_t>(port);
  cfg.watchdog_s = watchdogMs / 1000.0;
  sim::ArcosSimServer server(simulation, cfg);
  if (!server.start(err)) return fail("sim-serve", err);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::printf("{\"event\":\"listening\",\"uri\":\"%s\",\"port\":%u,\"scenario\":\"%s\",\"name\":\"%s\","
              "\"subclass\":\"%s\",\"watchdog_ms\":%d}\n",
              server.uri().c_str(), server.port(), sc->name.c_str(), cfg.name.c_str(), cfg.subclass.c_str(),
              watchdogMs);
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  auto nextReport = t0;
  while (!g_stop) {
    const auto now = std::chrono::steady_clock::now();
    const double t = std::chrono::duration<double>(now - t0).count();
    if (duration_s > 0 && t >= duration_s) break;
    if (report_s > 0 && now >= nextReport) {
      const Pose2D p = simulation->truePose();
      const Odometry o = simulation->odometry();
      std::printf("{\"t_s\":%.3f,\"client\":%s,\"x_m\":%.4f,\"y_m\":%.4f,\"theta_rad\":%.4f,\"v_mps\":%.4f,"
                  "\"w_radps\":%.4f,\"watchdog_stops\":%d,\"clients\":%d}\n",
                  t, server.clientConnected() ? "true" : "false", p.x_m, p.y_m, p.theta_rad, o.twist.v_mps,
                  o.twist.w_radps, server.watchdogStops(), server.clientsServed());
      std::fflush(stdout);
      nextReport += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(report_s));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  server.stop();
  std::printf("{\"event\":\"stopped\"}\n");
  return 0;
}

Register reg({"sim-serve", "serve the simulated robot as ARCOS over TCP on 127.0.0.1 (like MobileSim)", run});

}  // namespace
}  // namespace sightline::cli
