#include "packwave/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace packwave::cli {

Progress::Progress(bool quiet, double interval_seconds)
    : quiet_(quiet),
      tty_(isatty(fileno(stderr)) != 0),
      interval_(interval_seconds),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() { finish(); }

double Progress::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(const std::string& line) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (std::chrono::duration<double>(now - last_).count() < 0.2 && open_line_) return;
    std::fprintf(stderr, "\r\033[K%s", line.c_str());
    open_line_ = true;
  } else {
    if (std::chrono::duration<double>(now - last_).count() < interval_) return;
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
  last_ = now;
}

void Progress::finish() {
  if (open_line_) {
    std::fprintf(stderr, "\n");
    open_line_ = false;
  }
}

}  // namespace packwave::cli
