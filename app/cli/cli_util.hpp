#pragma once
// Small helpers shared by the CLI subcommands.
#include <string>

namespace sightline::cli {

// "render 12/100" on stderr, overwritten in place when stderr is a terminal.
class Progress {
 public:
  Progress(std::string label, long long total);
  void update(long long done);
  void finish();

 private:
  std::string label_;
  long long total_;
  bool tty_;
  double lastPrint_ = 0;
};

// Creates dir and parents; error message or "".
std::string makeDirs(const std::string& dir);
// One line "sightline-cli <cmd>: error: <msg>" on stderr; returns exit code 1.
int fail(const std::string& cmd, const std::string& msg);

}  // namespace sightline::cli
