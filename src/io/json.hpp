// A minimal JSON writer for the command line's --json output and summary files.
// Numbers are written with 17 significant digits (round-trip exact); non-finite
// numbers become null (JSON has no NaN).
#pragma once

#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.hpp"

namespace packwave {

class JsonObject {
 public:
  JsonObject& add(std::string_view key, double v) { return raw(key, number(v)); }
  JsonObject& add(std::string_view key, int v) { return raw(key, fmt::format("{}", v)); }
  JsonObject& add(std::string_view key, long v) { return raw(key, fmt::format("{}", v)); }
  JsonObject& add(std::string_view key, long long v) { return raw(key, fmt::format("{}", v)); }
  JsonObject& add(std::string_view key, unsigned long v) { return raw(key, fmt::format("{}", v)); }
  JsonObject& add(std::string_view key, bool v) { return raw(key, v ? "true" : "false"); }
  JsonObject& add(std::string_view key, std::string_view v) { return raw(key, quote(v)); }
  JsonObject& add(std::string_view key, const char* v) { return raw(key, quote(v)); }
  JsonObject& add(std::string_view key, const Mat3& m) { return add_matrix(key, m); }
  /// A dense matrix as an array of rows.
  template <class D>
  JsonObject& add_matrix(std::string_view key, const Eigen::MatrixBase<D>& m) {
    std::string s = "[";
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      s += r ? ", [" : "[";
      for (Eigen::Index c = 0; c < m.cols(); ++c) s += (c ? ", " : "") + number(m(r, c));
      s += "]";
    }
    return raw(key, s + "]");
  }
  template <class T>
  JsonObject& add(std::string_view key, const std::vector<T>& v) {
    std::string s = "[";
    for (size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + number(double(v[k]));
    return raw(key, s + "]");
  }
  JsonObject& add(std::string_view key, const JsonObject& o) { return raw(key, o.str()); }
  JsonObject& raw(std::string_view key, std::string_view json) {
    body_ += (body_.empty() ? "" : ",\n  ") + quote(key) + ": " + std::string(json);
    return *this;
  }
  [[nodiscard]] std::string str() const { return "{\n  " + body_ + "\n}"; }

  static std::string number(double v) {
    if (!std::isfinite(v)) return "null";
    return fmt::format("{:.17g}", v);
  }
  static std::string quote(std::string_view s) {
    std::string o = "\"";
    for (char c : s) {
      switch (c) {
        case '"': o += "\\\""; break;
        case '\\': o += "\\\\"; break;
        case '\n': o += "\\n"; break;
        case '\t': o += "\\t"; break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) o += fmt::format("\\u{:04x}", int(c));
          else o += c;
      }
    }
    return o + "\"";
  }

 private:
  std::string body_;
};

}  // namespace packwave
