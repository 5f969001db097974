// Progress reporting of the command line (the library never prints: it calls
// back, and this prints). On a terminal: one live line, rewritten in place. In a
// log (not a terminal): a plain line every `interval_seconds`.
#pragma once

#include <chrono>
#include <string>

namespace packwave::cli {

class Progress {
 public:
  explicit Progress(bool quiet = false, double interval_seconds = 10.0);
  ~Progress();
  /// Report a line; shown now on a terminal, or when the interval has elapsed in a log.
  void update(const std::string& line);
  /// End the live line (newline on a terminal).
  void finish();
  [[nodiscard]] double elapsed_seconds() const;

 private:
  bool quiet_;
  bool tty_;
  double interval_;
  bool open_line_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace packwave::cli
