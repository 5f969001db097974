// Little-endian binary buffers of the state file (io/state_file.hpp): a writer
// that appends trivially copyable values, and a reader that checks every read
// against the bytes left and names the file and the field when it fails.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/errors.hpp"
#include "core/types.hpp"

namespace packwave::binary {

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put(const Vec3& v) {
    for (int k = 0; k < 3; ++k) put(v[k]);
  }
  void put(const Mat3& m) {
    for (int k = 0; k < 9; ++k) put(m.data()[k]);
  }
  void put_text(std::string_view s) {
    put(static_cast<std::uint32_t>(s.size()));
    buf_.append(s.data(), s.size());
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put(static_cast<std::uint64_t>(v.size()));
    for (const auto& x : v) put(x);
  }
  std::string& str() { return buf_; }
  void reserve(std::size_t bytes) { buf_.reserve(bytes); }

 private:
  std::string buf_;
};

class Reader {
 public:
  Reader(std::string_view bytes, const std::string& source) : b_(bytes), source_(source) {}
  template <class T>
  T get(const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (pos_ + sizeof(T) > b_.size())
      throw InputError(fmt::format("{}: state file truncated while reading '{}' (byte {} of {})", source_,
                                   field, pos_, b_.size()));
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  double real(const char* field) {
    const double v = get<double>(field);
    if (!std::isfinite(v))
      throw InputError(fmt::format("{}: state file holds a non-finite number in '{}'", source_, field));
    return v;
  }
  Vec3 vec(const char* field) { return {real(field), real(field), real(field)}; }
  Mat3 mat(const char* field) {
    Mat3 m;
    for (int k = 0; k < 9; ++k) m.data()[k] = real(field);
    return m;
  }
  std::string text(const char* field) {
    const auto n = get<std::uint32_t>(field);
    if (n > b_.size() - pos_)
      throw InputError(fmt::format("{}: state file truncated in the text of '{}'", source_, field));
    std::string s(b_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  /// A count of elements of at least `bytes_each` bytes: checked against the
  /// bytes that remain before anything is allocated (a corrupted count must
  /// not become a huge allocation; found by fuzz/fuzz_state.cpp).
  std::uint64_t count(const char* field, std::uint64_t max, std::uint64_t bytes_each) {
    const auto n = get<std::uint64_t>(field);
    if (n > max)
      throw InputError(fmt::format("{}: state file field '{}' has count {} (at most {} expected)", source_,
                                   field, n, max));
    if (n * bytes_each > b_.size() - pos_)
      throw InputError(
          fmt::format("{}: state file truncated: field '{}' counts {} elements, more than the {} "
                      "bytes left hold",
                      source_, field, n, b_.size() - pos_));
    return n;
  }
  [[nodiscard]] bool at_end() const { return pos_ == b_.size(); }
  [[nodiscard]] const std::string& source() const { return source_; }

 private:
  std::string_view b_;
  size_t pos_ = 0;
  const std::string& source_;
};

}  // namespace packwave::binary
