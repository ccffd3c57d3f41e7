#pragma once
// sightline-cli subcommands register themselves here; main() dispatches.
#include <functional>
#include <string>
#include <vector>

namespace sightline::cli {

struct Command {
  std::string name;
  std::string summary;
  // argv[0] is the subcommand name. Returns the process exit code.
  std::function<int(int argc, char** argv)> run;
};

std::vector<Command>& registry();

struct Register {
  explicit Register(Command c) { registry().push_back(std::move(c)); }
};

}  // namespace sightline::cli
