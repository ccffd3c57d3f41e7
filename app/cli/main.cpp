// sightline-cli: headless entry point. Subcommands live in cmd_*.cpp and
// register themselves; this file only dispatches.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "command.hpp"

namespace sightline::cli {
std::vector<Command>& registry() {
  static std::vector<Command> r;
  return r;
}
}  // namespace sightline::cli

namespace {
void usage() {
  std::printf("sightline-cli %s — monocular obstacle detection workbench (headless)\n\n", SIGHTLINE_VERSION);
  std::printf("Usage: sightline-cli <command> [options]   (sightline-cli <command> --help)\n\nCommands:\n");
  for (const auto& c : sightline::cli::registry()) std::printf("  %-12s %s\n", c.name.c_str(), c.summary.c_str());
  std::printf("\nOptions:\n  --help       this text\n  --version    print the version\n");
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage();
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    usage();
    return 0;
  }
  if (cmd == "--version") {
    std::printf("sightline-cli %s\n", SIGHTLINE_VERSION);
    return 0;
  }
  for (const auto& c : sightline::cli::registry()) {
    if (c.name != cmd) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sightline-cli %s: error: %s\n", cmd.c_str(), e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "sightline-cli: unknown command '%s' (try --help)\n", cmd.c_str());
  return 2;
}
