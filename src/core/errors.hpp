// Error-handling rule (see ARCHITECTURE.md, "Errors"):
//  - bad input (files, keys, values a user supplied) -> InputError, always on;
//  - system failures (a file cannot be written)      -> IoError;
//  - expected numerical outcomes (no equilibrium, singular matrix) are *returned*
//    status values, never exceptions;
//  - programmer errors are asserts.
// The library never prints; the CLI catches these, prints one message, and sets
// the exit code.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace packwave {

/// Bad input: a file, key or value the user supplied. The message names the
/// file, the key or line, and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Several input errors found at once (e.g. a configuration file); what() joins them.
class InputErrors : public InputError {
 public:
  explicit InputErrors(std::vector<std::string> messages)
      : InputError(join(messages)), messages_(std::move(messages)) {}
  [[nodiscard]] const std::vector<std::string>& messages() const { return messages_; }

 private:
  static std::string join(const std::vector<std::string>& m) {
    std::string out;
    for (const auto& s : m) {
      if (!out.empty()) out += '\n';
      out += s;
    }
    return out;
  }
  std::vector<std::string> messages_;
};

/// A system failure: a file could not be opened, written or renamed.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A numerical blow-up detected during a run (NaN, runaway displacement).
/// The simulation keeps its last good state; the message says what to change.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace packwave
