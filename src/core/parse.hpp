// The whole of a text as a number: the one parser of numbers given as text
// (command-line values, CSV fields, checkpoint records). Leading white space is
// skipped (as strtod and stol do); anything after the number makes it not one.
#pragma once

#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

namespace packwave {

/// A real number, infinities included, NaN excluded; callers that need a
/// finite value check it.
[[nodiscard]] inline std::optional<double> parse_real(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || std::isnan(v)) return std::nullopt;
  return v;
}

/// An integer in the range of long.
[[nodiscard]] inline std::optional<long> parse_integer(const std::string& text) {
  try {
    size_t used = 0;
    const long v = std::stol(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

}  // namespace packwave
