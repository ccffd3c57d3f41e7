#include "cli_util.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "sightline/common/types.hpp"

namespace sightline::cli {

Progress::Progress(std::string label, long long total)
    : label_(std::move(label)), total_(total), tty_(isatty(fileno(stderr)) != 0) {}

void Progress::update(long long done) {
  const double now = monotonicSeconds();
  if (!tty_ || now - lastPrint_ < 0.1) return;
  lastPrint_ = now;
  if (total_ > 0)
    std::fprintf(stderr, "\r%s %lld/%lld (%.0f%%)", label_.c_str(), done, total_, 100.0 * done / total_);
  else
    std::fprintf(stderr, "\r%s %lld", label_.c_str(), done);
  std::fflush(stderr);
}

void Progress::finish() {
  if (tty_) std::fprintf(stderr, "\r\033[K");
}

std::string makeDirs(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "cannot create folder '" + dir + "': " + ec.message();
  return {};
}

int fail(const std::string& cmd, const std::string& msg) {
  std::fprintf(stderr, "sightline-cli %s: error: %s\n", cmd.c_str(), msg.c_str());
  return 1;
}

}  // namespace sightline::cli
